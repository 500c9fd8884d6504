#include "daemon/artifacts/scan_files.h"

#include <cerrno>
#include <cstring>
#include <fstream>

#include "core/cloud/cloud_io.h"
#include "core/common/error.h"
#include "daemon/artifacts/scan_image.h"
#include "hal/camera/image_files.h"

namespace pelletcell::artifacts {

std::string scan_file_stem(int scan_index) {
  char stem[32];
  std::snprintf(stem, sizeof stem, "scan_%03d", scan_index);
  return stem;
}

ScanFiles write_scan_files(const std::string& run_dir, int scan_index, const PointCloud& cloud,
                           const std::vector<Detection>& detections, const PickPlan& plan, const BinSpec& bin) {
  const std::string stem = run_dir + "/" + scan_file_stem(scan_index);
  ScanFiles files{stem + ".ply", stem + ".png"};
  write_cloud(files.ply_path, cloud);

  std::string caption = "scan " + std::to_string(scan_index) + ": " + std::to_string(detections.size()) +
                        " detections, " + std::to_string(plan.batch.size()) + " in the batch";
  const auto png = render_scan_png({&cloud, &detections, &plan, caption}, bin, ScanImageFrame(bin));
  std::ofstream out(files.png_path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(png.data()), static_cast<std::streamsize>(png.size()));
  if (!out.flush()) throw FileFormatError(files.png_path + ": cannot write");
  return files;
}

std::string write_camera_picture(const std::string& run_dir, int scan_index, const camera::CameraFrame& frame) {
  char name[32];
  std::snprintf(name, sizeof name, "camera_%03d.png", scan_index);
  const std::string path = run_dir + "/" + name;
  camera::write_image_file(path, frame);
  return path;
}

EventLog::EventLog(const std::string& path) : path_(path), file_(std::fopen(path.c_str(), "a"), &std::fclose) {
  if (!file_) throw FileFormatError(path + ": cannot open for append: " + std::strerror(errno));
}

void EventLog::append(std::string_view json_object) {
  std::string line(json_object);
  for (char& c : line) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  line += '\n';
  const std::lock_guard lock(mutex_);
  if (std::fwrite(line.data(), 1, line.size(), file_.get()) != line.size() || std::fflush(file_.get()) != 0) {
    throw FileFormatError(path_ + ": cannot append: " + std::strerror(errno));
  }
}

}  // namespace pelletcell::artifacts
