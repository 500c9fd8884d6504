// Picture files by extension: PGM through pgm_format.cpp, PNG through OpenCV.
#include "hal/camera/image_files.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/common/error.h"
#include "hal/camera/camera_stream.h"

namespace pelletcell::camera {
namespace {

std::string lower_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

}  // namespace

CameraFrame read_image_file(const std::string& path) {
  const std::string ext = lower_extension(path);
  if (ext == ".pgm") {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw FileFormatError(path + ": cannot be read");
    const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    return parse_pgm(bytes, path);
  }
  if (ext != ".png") throw FileFormatError(path + ": not a .pgm or .png file");
  if (!std::filesystem::is_regular_file(path)) throw FileFormatError(path + ": cannot be read");
  cv::Mat image = cv::imread(path, cv::IMREAD_UNCHANGED);
  if (image.empty()) throw FileFormatError(path + ": not a PNG that OpenCV can decode");
  if (image.depth() != CV_8U) throw FileFormatError(path + ": not an 8-bit image");
  if (image.channels() == 3) cv::cvtColor(image, image, cv::COLOR_BGR2GRAY);
  if (image.channels() == 4) cv::cvtColor(image, image, cv::COLOR_BGRA2GRAY);
  if (image.channels() != 1) throw FileFormatError(path + ": " + std::to_string(image.channels()) + " channels");
  CameraFrame frame;
  frame.width = image.cols;
  frame.height = image.rows;
  frame.pixels.resize(static_cast<std::size_t>(image.cols) * static_cast<std::size_t>(image.rows));
  for (int v = 0; v < image.rows; ++v) {
    std::copy_n(image.ptr<std::uint8_t>(v), image.cols, frame.pixels.begin() + static_cast<std::ptrdiff_t>(v) * image.cols);
  }
  return frame;
}

void write_image_file(const std::string& path, const CameraFrame& frame) {
  if (frame.width <= 0 || frame.height <= 0 ||
      frame.pixels.size() != static_cast<std::size_t>(frame.width) * static_cast<std::size_t>(frame.height)) {
    throw FileFormatError(path + ": frame has no consistent size to write");
  }
  const std::string ext = lower_extension(path);
  if (ext == ".pgm") {
    const std::vector<std::uint8_t> bytes = encode_pgm(frame);
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
    if (!out) throw FileFormatError(path + ": cannot be written");
    return;
  }
  if (ext != ".png") throw FileFormatError(path + ": write .pgm or .png");
  const cv::Mat image(frame.height, frame.width, CV_8UC1, const_cast<std::uint8_t*>(frame.pixels.data()));
  bool written = false;
  try {
    written = cv::imwrite(path, image);
  } catch (const cv::Exception& e) {
    throw FileFormatError(path + ": " + e.what());
  }
  if (!written) throw FileFormatError(path + ": cannot be written");
}

std::vector<std::string> list_image_files(const std::string& directory) {
  std::error_code error;
  if (!std::filesystem::is_directory(directory, error)) throw FileFormatError(directory + ": not a directory");
  std::vector<std::string> files;
  for (const auto& entry : std::filesystem::directory_iterator(directory, error)) {
    if (!entry.is_regular_file()) continue;
    const std::string ext = lower_extension(entry.path().string());
    if (ext == ".pgm" || ext == ".png") files.push_back(entry.path().string());
  }
  if (error) throw FileFormatError(directory + ": " + error.message());
  std::sort(files.begin(), files.end());
  return files;
}

}  // namespace pelletcell::camera
