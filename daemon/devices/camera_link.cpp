#include "daemon/devices/camera_link.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <exception>

namespace pelletcell::devices {

namespace {

using Clock = std::chrono::steady_clock;

Clock::duration ms(double value) {
  return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double, std::milli>(std::max(0.0, value)));
}

}  // namespace

const char* to_string(CameraLinkState state) {
  switch (state) {
    case CameraLinkState::disabled: return "disabled";
    case CameraLinkState::connecting: return "connecting";
    case CameraLinkState::connected: return "connected";
    case CameraLinkState::reconnecting: return "reconnecting";
    case CameraLinkState::faulted: return "faulted";
  }
  return "?";
}

CameraLinkSettings camera_link_settings_from(const CameraSpec& camera) {
  CameraLinkSettings settings;
  settings.enabled = camera.enabled;
  settings.source = camera::settings_from(camera);
  settings.source.replay_loop = true;
  return settings;
}

std::int64_t CameraLink::now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch()).count();
}

CameraLink::CameraLink(SourceFactory make_source)
    : make_source_(make_source ? std::move(make_source) : SourceFactory(camera::make_camera_source)) {}

CameraLink::~CameraLink() { stop(); }

void CameraLink::start(const CameraLinkSettings& settings) {
  {
    const std::lock_guard lock(mutex_);
    if (started_) return;
    started_ = true;
    settings_ = settings;
    status_ = CameraLinkStatus{};
    if (!settings.enabled) {
      spdlog::info("camera: disabled (camera.enabled false); the cell runs without pictures");
      return;
    }
    status_.device = camera::device_name(settings.source);
  }
  try {
    source_ = make_source_(settings.source);
  } catch (const std::exception& e) {
    const std::lock_guard lock(mutex_);
    status_.state = CameraLinkState::faulted;
    status_.last_error = e.what();
    spdlog::warn("camera: faulted, the cell runs without pictures: {}", e.what());
    return;
  }
  {
    const std::lock_guard lock(mutex_);
    status_.state = CameraLinkState::connecting;
  }
  thread_ = std::thread([this] { run(); });
}

void CameraLink::stop() {
  {
    const std::lock_guard lock(mutex_);
    if (stopping_ || !thread_.joinable()) return;
    stopping_ = true;
  }
  changed_.notify_all();
  source_->deactivate();  // ends a grab in progress
  thread_.join();
}

CameraLinkStatus CameraLink::status() const {
  const std::lock_guard lock(mutex_);
  CameraLinkStatus status = status_;
  if (latest_) status.latest_age_ms = static_cast<double>(now_ns() - latest_->host_receive_ns) / 1e6;
  return status;
}

std::optional<camera::CameraFrame> CameraLink::latest() const {
  const std::lock_guard lock(mutex_);
  return latest_;
}

std::optional<camera::CameraFrame> CameraLink::grab_fresh(std::int64_t after_ns, double timeout_ms) {
  std::unique_lock lock(mutex_);
  const auto hopeless = [&] {
    return stopping_ || status_.state == CameraLinkState::disabled || status_.state == CameraLinkState::faulted;
  };
  const auto fresh = [&] { return latest_ && latest_grab_started_ns_ >= after_ns; };
  if (hopeless()) return std::nullopt;
  if (!fresh()) {
    wanted_after_ns_ = std::max(wanted_after_ns_, after_ns);
    changed_.notify_all();
    changed_.wait_for(lock, ms(timeout_ms), [&] { return fresh() || hopeless(); });
  }
  if (!fresh()) return std::nullopt;
  return latest_;
}

void CameraLink::record_failure(const std::string& error) {
  const std::lock_guard lock(mutex_);
  ++status_.failures;
  status_.last_error = error;
  const CameraLinkState before = status_.state;
  status_.state = status_.frames > 0 ? CameraLinkState::reconnecting : CameraLinkState::connecting;
  // One line per change of state, not one per retry (a camera down for hours would flood the log).
  if (before == CameraLinkState::connected) {
    spdlog::warn("camera: reconnecting (the cell runs on without pictures meanwhile): {}", error);
  } else if (status_.failures == 1) {
    spdlog::warn("camera: not reachable yet, retrying with backoff: {}", error);
  }
}

void CameraLink::run() {
  try {
    source_->activate();  // sim: one bounded connect attempt; a failure shows in the first grab
  } catch (const std::exception& e) {
    record_failure(e.what());  // an exception must not leave this thread (it would end the daemon)
  }
  double backoff_ms = settings_.backoff_min_ms;
  const double grab_timeout_ms = settings_.source.timeout_ms;
  std::unique_lock lock(mutex_);
  while (!stopping_) {
    lock.unlock();
    const std::int64_t started_ns = now_ns();
    std::optional<camera::CameraFrame> frame;
    std::string error;
    try {
      frame = source_->grab(grab_timeout_ms);
    } catch (const std::exception& e) {
      error = e.what();
    }
    if (!frame) {
      record_failure(error);
      lock.lock();
      changed_.notify_all();
      changed_.wait_for(lock, ms(backoff_ms), [&] { return stopping_; });
      backoff_ms = std::min(settings_.backoff_max_ms, backoff_ms * 2);
      continue;
    }
    backoff_ms = settings_.backoff_min_ms;
    lock.lock();
    if (status_.state != CameraLinkState::connected) {
      spdlog::info("camera: connected to {} ({}x{})", status_.device, frame->width, frame->height);
    }
    status_.state = CameraLinkState::connected;
    ++status_.frames;
    status_.width = frame->width;
    status_.height = frame->height;
    status_.counter = frame->counter;
    latest_ = std::move(frame);
    latest_grab_started_ns_ = started_ns;
    changed_.notify_all();
    changed_.wait_for(lock, ms(settings_.idle_grab_interval_ms), [&] { return stopping_ || wanted_after_ns_ > latest_grab_started_ns_; });
  }
  lock.unlock();
  source_->deactivate();
}

}  // namespace pelletcell::devices
