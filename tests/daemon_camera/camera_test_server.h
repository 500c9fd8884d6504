#pragma once
// A CameraStreamServer on loopback that serves a known picture: pixel (u, v) = (u + 3 v + shift)
// mod 256, so a test can tell its frames apart (shift) and check every byte.
#include <atomic>
#include <cstdint>
#include <memory>

#include "hal/camera/camera_frame.h"
#include "sim_hal/camera/camera_stream_server.h"

namespace pelletcell::testing {

inline camera::CameraFrame pattern_frame(int width, int height, int shift) {
  camera::CameraFrame frame;
  frame.width = width;
  frame.height = height;
  frame.exposure_us = 2000;
  frame.pixels.resize(static_cast<std::size_t>(width) * static_cast<std::size_t>(height));
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) {
      frame.pixels[static_cast<std::size_t>(v) * static_cast<std::size_t>(width) + static_cast<std::size_t>(u)] =
          static_cast<std::uint8_t>((u + 3 * v + shift) % 256);
    }
  }
  return frame;
}

struct PatternCamera {
  int width = 64, height = 48;
  std::atomic<int> shift{0};
  std::unique_ptr<sim::CameraStreamServer> server;

  explicit PatternCamera(std::uint16_t port = 0) { restart(port); }
  void restart(std::uint16_t port) {
    server = std::make_unique<sim::CameraStreamServer>("127.0.0.1", port, 10,
                                                       [this] { return pattern_frame(width, height, shift.load()); });
    server->start();
  }
  std::uint16_t port() const { return server->port(); }
};

}  // namespace pelletcell::testing
