#pragma once
// The simulated scanner's side of the profile stream (wire format: hal/llt_scanner/profile_stream.h).
// One TCP listener with its own poll thread; one streaming client at a time (a new connection
// replaces the old one). publish() never blocks and never throws: frames go through a bounded
// queue to the thread, a full queue drops the frame (counted), a malformed profile is rejected
// (counted).
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include "core/scan/profile.h"
#include "core/scan/profile_codec.h"

namespace pelletcell::sim {

class ProfileStreamServer {
 public:
  // port 0: ephemeral (port() tells after start()). Additions beyond docs/cell-architecture.md:
  // the transfer mode on the wire and the queue bound (frames).
  ProfileStreamServer(std::string address, std::uint16_t port,
                      ProfileTransferMode mode = ProfileTransferMode::partial_xz,
                      std::size_t queue_capacity = 256);
  ~ProfileStreamServer();
  ProfileStreamServer(const ProfileStreamServer&) = delete;
  ProfileStreamServer& operator=(const ProfileStreamServer&) = delete;

  void start();  // binds and listens; DeviceError naming address:port if that fails
  void stop();   // returns quickly; the client is disconnected, queued frames discarded
  std::uint16_t port() const;

  bool streaming() const;                // a client has sent START (and not STOP)
  void publish(const Profile& profile);  // never blocks; a slow client drops frames (counted)
  std::uint64_t published() const;       // frames accepted into the queue
  std::uint64_t dropped() const;         // frames refused because the queue was full

  // Additions: observability for tests and the sim's log.
  std::uint64_t sent() const;            // frames completely written to a client
  std::uint64_t clients_accepted() const;
  std::uint64_t bad_commands() const;    // client lines that were not START/STOP (client dropped)
  std::uint64_t rejected() const;        // profiles publish() could not encode (x/z sizes differ,
                                         // too few or too many points, counter beyond 24 bits)
  std::size_t queued() const;            // frames waiting now (<= queue_capacity)
  ProfileTransferMode mode() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace pelletcell::sim
