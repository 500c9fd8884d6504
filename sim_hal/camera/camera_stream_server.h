#pragma once
// The simulated camera's TCP server (wire format: hal/camera/camera_stream.h, docs/camera.md).
// One thread accepts clients and reads their command lines: GRAB renders one frame now and
// sends it to that client; START / STOP make the client one of the streaming ones, which get
// one frame per 1 / frame_rate_hz (rendered once for all of them). A client that sends anything
// else, a line over 64 bytes, or does not take a frame within 2 s is dropped (counted).
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "hal/camera/camera_frame.h"

namespace pelletcell::sim {

class CameraStreamServer {
 public:
  // Renders the world as it is now; called on the server thread. Its counter and capture
  // time are set by the server. An exception ends that request (the asking client is dropped).
  using RenderFn = std::function<camera::CameraFrame()>;

  CameraStreamServer(std::string address, std::uint16_t port, double frame_rate_hz, RenderFn render);  // port 0: ephemeral
  ~CameraStreamServer();  // stop()
  CameraStreamServer(const CameraStreamServer&) = delete;
  CameraStreamServer& operator=(const CameraStreamServer&) = delete;

  void start();  // DeviceError naming the address when it cannot listen
  void stop();   // closes every client and the port; start() may follow
  std::uint16_t port() const;
  bool running() const;

  std::size_t clients() const;
  bool streaming() const;  // some client has sent START (and not STOP)
  std::uint64_t frames_rendered() const;
  std::uint64_t frames_sent() const;
  std::uint64_t clients_dropped() const;  // bad command, slow reader, render failure
  std::uint64_t bad_commands() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace pelletcell::sim
