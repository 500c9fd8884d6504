#pragma once
// Where the simulated scanner's profiles go. In pelletcell-sim this is the TCP profile stream
// (sim_hal/scanner_stream ProfileStreamServer, docs/cell-architecture.md); tests may put a
// collector here instead. publish() must never block (the capture thread keeps the sensor clock).
#include <cstdint>
#include <memory>
#include <string>

#include "core/scan/profile.h"

namespace pelletcell::sim {

class ProfilePublisher {
 public:
  virtual ~ProfilePublisher() = default;
  virtual void start() = 0;  // throws DeviceError when it cannot listen
  virtual void stop() = 0;
  virtual std::uint16_t port() const = 0;
  virtual bool streaming() const = 0;  // a client wants profiles now
  virtual void publish(const Profile& profile) = 0;
  virtual std::uint64_t published() const = 0;
  virtual std::uint64_t dropped() const = 0;
};

// The ProfileStreamServer on address:port (0: ephemeral). When the stream server is not built
// into this binary, a publisher that never streams (and says so in the log at start()).
std::unique_ptr<ProfilePublisher> make_stream_publisher(const std::string& address, std::uint16_t port);

}  // namespace pelletcell::sim
