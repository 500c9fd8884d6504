// Built when sim_hal/scanner_stream is absent: the cell runs without a scanner stream.
#include <spdlog/spdlog.h>

#include "sim_hal/cell_server/profile_publisher.h"

namespace pelletcell::sim {
namespace {

class NoStream : public ProfilePublisher {
 public:
  explicit NoStream(std::uint16_t port) : port_(port) {}
  void start() override { spdlog::warn("pelletcell-sim: built without sim_hal/scanner_stream: no profiles are served"); }
  void stop() override {}
  std::uint16_t port() const override { return port_; }
  bool streaming() const override { return false; }
  void publish(const Profile&) override {}
  std::uint64_t published() const override { return 0; }
  std::uint64_t dropped() const override { return 0; }

 private:
  std::uint16_t port_;
};

}  // namespace

std::unique_ptr<ProfilePublisher> make_stream_publisher(const std::string&, std::uint16_t port) {
  return std::make_unique<NoStream>(port);
}

}  // namespace pelletcell::sim
