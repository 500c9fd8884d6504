#include "daemon/artifacts/artifact_observer.h"

#include <spdlog/spdlog.h>

#include <chrono>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "core/common/error.h"

namespace pelletcell::artifacts {

std::string event_line(const cell::CellEvent& event) {
  nlohmann::ordered_json line = {{"seq", event.seq}, {"t_ns", event.t_ns}, {"kind", event.kind}};
  const auto body = nlohmann::ordered_json::parse(event.json, nullptr, false);
  if (body.is_object()) {
    for (const auto& item : body.items()) line[item.key()] = item.value();
  } else {
    line["raw"] = event.json;  // kept as text: the log must not lose an event it cannot read
  }
  return line.dump();
}

namespace {
std::string created(const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw FileFormatError(dir + ": cannot create the run directory: " + ec.message());
  return dir;
}
}  // namespace

RunArtifacts::RunArtifacts(const std::string& run_dir, const BinSpec& bin, CameraShot camera)
    : run_dir_(created(run_dir)),
      bin_(bin),
      camera_(std::move(camera)),
      events_(run_dir + "/events.jsonl"),
      worker_([this] { work(); }) {}

RunArtifacts::~RunArtifacts() {
  {
    const std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  changed_.notify_all();
  worker_.join();
}

void RunArtifacts::on_event(const cell::CellEvent& event) {
  try {
    events_.append(event_line(event));
  } catch (const std::exception& e) {
    spdlog::warn("run artifacts: {}", e.what());
  }
}

void RunArtifacts::on_scan(int scan_index, const cell::ScanData& scan, const std::vector<Detection>& detections,
                           const PickPlan& plan) {
  const std::int64_t now_ns =
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch()).count();
  {
    const std::lock_guard lock(mutex_);
    queue_.push_back({scan_index, scan.cloud, detections, plan, now_ns});
  }
  changed_.notify_all();
}

void RunArtifacts::flush() {
  std::unique_lock lock(mutex_);
  changed_.wait(lock, [&] { return queue_.empty() && !busy_; });
}

int RunArtifacts::scans_written() const {
  const std::lock_guard lock(mutex_);
  return written_;
}

int RunArtifacts::camera_pictures_written() const {
  const std::lock_guard lock(mutex_);
  return camera_written_;
}

void RunArtifacts::write_camera_picture_for(const ScanJob& job) {
  using Clock = std::chrono::steady_clock;
  const auto ms_since = [](Clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  };
  try {
    const auto asked = Clock::now();
    const auto frame = camera_(job.scan_done_ns);
    if (!frame) {
      spdlog::warn("run artifacts: scan {}: no camera picture (no frame from the camera in time)", job.index);
      return;
    }
    const double waited_ms = ms_since(asked);
    const auto writing = Clock::now();
    const std::string path = write_camera_picture(run_dir_, job.index, *frame);
    // One line a scan: what the picture cost (waiting for a fresh frame, encoding and writing).
    spdlog::info("run artifacts: {} ({}x{}, frame after {:.0f} ms, written in {:.1f} ms)", path, frame->width,
                 frame->height, waited_ms, ms_since(writing));
    const std::lock_guard lock(mutex_);
    ++camera_written_;
  } catch (const std::exception& e) {
    spdlog::warn("run artifacts: scan {}: camera picture: {}", job.index, e.what());
  }
}

void RunArtifacts::work() {
  std::unique_lock lock(mutex_);
  for (;;) {
    changed_.wait(lock, [&] { return stopping_ || !queue_.empty(); });
    if (queue_.empty()) return;  // stopping, nothing left
    ScanJob job = std::move(queue_.front());
    queue_.pop_front();
    busy_ = true;
    lock.unlock();
    if (camera_) write_camera_picture_for(job);
    bool ok = false;
    try {
      const auto files = write_scan_files(run_dir_, job.index, job.cloud, job.detections, job.plan, bin_);
      spdlog::debug("run artifacts: {} and {}", files.ply_path, files.png_path);
      ok = true;
    } catch (const std::exception& e) {
      spdlog::warn("run artifacts: scan {}: {}", job.index, e.what());
    }
    lock.lock();
    busy_ = false;
    if (ok) ++written_;
    changed_.notify_all();
  }
}

}  // namespace pelletcell::artifacts
