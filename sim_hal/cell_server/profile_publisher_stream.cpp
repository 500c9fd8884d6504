// The profile stream of docs/cell-architecture.md behind ProfilePublisher.
#include "sim_hal/cell_server/profile_publisher.h"
#include "sim_hal/scanner_stream/profile_stream_server.h"

namespace pelletcell::sim {
namespace {

class StreamPublisher : public ProfilePublisher {
 public:
  StreamPublisher(const std::string& address, std::uint16_t port) : server_(address, port) {}
  void start() override { server_.start(); }
  void stop() override { server_.stop(); }
  std::uint16_t port() const override { return server_.port(); }
  bool streaming() const override { return server_.streaming(); }
  void publish(const Profile& profile) override { server_.publish(profile); }
  std::uint64_t published() const override { return server_.published(); }
  std::uint64_t dropped() const override { return server_.dropped(); }

 private:
  ProfileStreamServer server_;
};

}  // namespace

std::unique_ptr<ProfilePublisher> make_stream_publisher(const std::string& address, std::uint16_t port) {
  return std::make_unique<StreamPublisher>(address, port);
}

}  // namespace pelletcell::sim
