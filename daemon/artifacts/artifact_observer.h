#pragma once
// The daemon's CellObserver for a run directory: every event becomes a line of events.jsonl
// (written and flushed before on_event returns), every scan its scan_NNN.ply and scan_NNN.png
// (written on a worker thread of this class so that the controller does not wait for the disk).
// With a camera, each scan also gets camera_NNN.png: a frame taken after on_scan was called,
// fetched and written on the same worker thread (first, so the picture is close to the scan).
// A file that cannot be written, or a camera that gives no frame, is logged, never thrown into
// the controller.
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "core/cell/cell_controller.h"
#include "core/config/cell_config.h"
#include "daemon/artifacts/scan_files.h"
#include "hal/camera/camera_frame.h"

namespace pelletcell::artifacts {

class RunArtifacts : public cell::CellObserver {
 public:
  // A camera frame whose grab began at or after after_ns (CLOCK_MONOTONIC, steady_clock), waiting
  // as long as it sees fit; nullopt when there is none. Called on the worker thread.
  using CameraShot = std::function<std::optional<camera::CameraFrame>(std::int64_t after_ns)>;

  // run_dir is created if missing; FileFormatError if that or opening events.jsonl fails.
  // An empty camera: no camera pictures.
  RunArtifacts(const std::string& run_dir, const BinSpec& bin, CameraShot camera = {});
  ~RunArtifacts() override;  // writes the scans still queued, then stops the worker
  RunArtifacts(const RunArtifacts&) = delete;
  RunArtifacts& operator=(const RunArtifacts&) = delete;

  void on_event(const cell::CellEvent& event) override;
  void on_scan(int scan_index, const cell::ScanData& scan, const std::vector<Detection>& detections,
               const PickPlan& plan) override;

  void flush();  // returns when every queued scan is on disk
  int scans_written() const;
  int camera_pictures_written() const;

 private:
  struct ScanJob {
    int index;
    PointCloud cloud;
    std::vector<Detection> detections;
    PickPlan plan;
    std::int64_t scan_done_ns;  // when on_scan was called
  };
  void write_camera_picture_for(const ScanJob& job);
  void work();

  std::string run_dir_;
  BinSpec bin_;
  CameraShot camera_;
  EventLog events_;
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<ScanJob> queue_;
  bool busy_ = false, stopping_ = false;
  int written_ = 0, camera_written_ = 0;
  std::thread worker_;
};

// The line events.jsonl gets for one event: its JSON object with "seq" and "t_ns" put first.
std::string event_line(const cell::CellEvent& event);

}  // namespace pelletcell::artifacts
