#include "sim_hal/scanner_stream/profile_stream_server.h"

#include "core/common/error.h"

namespace pelletcell::sim {

struct ProfileStreamServer::Impl {
  ProfileTransferMode mode;
};

ProfileStreamServer::ProfileStreamServer(std::string, std::uint16_t, ProfileTransferMode mode,
                                         std::size_t)
    : impl_(std::make_unique<Impl>(Impl{mode})) {}
ProfileStreamServer::~ProfileStreamServer() = default;
void ProfileStreamServer::start() { throw DeviceError("ProfileStreamServer: being implemented"); }
void ProfileStreamServer::stop() {}
std::uint16_t ProfileStreamServer::port() const { return 0; }
bool ProfileStreamServer::streaming() const { return false; }
void ProfileStreamServer::publish(const Profile&) {}
std::uint64_t ProfileStreamServer::published() const { return 0; }
std::uint64_t ProfileStreamServer::dropped() const { return 0; }
std::uint64_t ProfileStreamServer::sent() const { return 0; }
std::uint64_t ProfileStreamServer::clients_accepted() const { return 0; }
std::uint64_t ProfileStreamServer::bad_commands() const { return 0; }
std::size_t ProfileStreamServer::queued() const { return 0; }
ProfileTransferMode ProfileStreamServer::mode() const { return impl_->mode; }

}  // namespace pelletcell::sim
