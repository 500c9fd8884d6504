#pragma once
// The files of one run directory: per scan `scan_NNN.ply` (the assembled cloud, base frame, mm)
// and `scan_NNN.png` (scan_image.h), `camera_NNN.png` (the camera's picture after the scan), and `events.jsonl` (one JSON object a line, flushed each
// line so that a crash loses nothing already reported).
#include <cstdio>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <vector>

#include "core/cloud/point_cloud.h"
#include "core/config/cell_config.h"
#include "core/detection/detector.h"
#include "core/picking/pick_planner.h"
#include "hal/camera/camera_frame.h"

namespace pelletcell::artifacts {

// "scan_007" for 7: the stem of that scan's files.
std::string scan_file_stem(int scan_index);

struct ScanFiles {
  std::string ply_path, png_path;
};

// Writes both files of one scan into run_dir (which must exist). Throws FileFormatError when a
// file cannot be written.
ScanFiles write_scan_files(const std::string& run_dir, int scan_index, const PointCloud& cloud,
                           const std::vector<Detection>& detections, const PickPlan& plan, const BinSpec& bin);

// run_dir/camera_NNN.png: the frame as an 8-bit grey PNG, pixel for pixel. Returns the path;
// FileFormatError when it cannot be written.
std::string write_camera_picture(const std::string& run_dir, int scan_index, const camera::CameraFrame& frame);

// Appends lines to a file; thread-safe; each line is flushed before append returns.
class EventLog {
 public:
  explicit EventLog(const std::string& path);  // opens for append; FileFormatError if it cannot
  void append(std::string_view json_object);   // one line; a newline inside is replaced by a space
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::mutex mutex_;
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> file_;
};

}  // namespace pelletcell::artifacts
