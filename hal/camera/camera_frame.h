#pragma once
// One picture from a camera source: 8-bit mono pixels, row-major, plus where it came from in
// time. Shared by the drivers (hal/camera) and the simulated camera (sim_hal/camera).
#include <cstddef>
#include <cstdint>
#include <vector>

namespace pelletcell::camera {

struct CameraFrame {
  int width = 0, height = 0;
  std::vector<std::uint8_t> pixels;  // width * height bytes, row v at v * width
  std::uint64_t counter = 0;         // frames the device has taken (gaps: frames nobody asked for)
  double exposure_us = 0;
  std::int64_t capture_ns = 0;       // the device's own clock at exposure (sim: its monotonic clock); 0 unknown
  std::int64_t host_receive_ns = 0;  // CLOCK_MONOTONIC on the host when the frame was complete

  std::uint8_t at(int u, int v) const {
    return pixels[static_cast<std::size_t>(v) * static_cast<std::size_t>(width) + static_cast<std::size_t>(u)];
  }
};

}  // namespace pelletcell::camera
