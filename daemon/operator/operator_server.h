#pragma once
// The operator socket server: one thread, poll() over the listening socket and every client.
// Each request line gets one reply line; "events" turns a connection into an event stream fed
// by publish_event(). Writes are non-blocking with a bounded queue per client, so a stuck
// client can neither block the daemon nor grow its memory (it is dropped instead).
#include <sys/types.h>

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <thread>

#include "daemon/operator/operator_backend.h"

namespace pelletcell::daemon {

struct OperatorServerSettings {
  std::string socket_path;
  std::optional<gid_t> socket_group;       // members may connect; nullopt: root and our uid only
  std::size_t max_line = 64 * 1024;
  std::size_t max_clients = 64;
  std::size_t max_queued_bytes = 1 << 20;  // per client; beyond: the client is disconnected
};

struct OperatorServerCounters {
  std::uint64_t connections = 0, refused_peers = 0, requests = 0, bad_requests = 0,
                events_published = 0, slow_clients_dropped = 0;
};

class OperatorServer {
 public:
  OperatorServer(OperatorBackend& backend, OperatorServerSettings settings);
  ~OperatorServer();
  OperatorServer(const OperatorServer&) = delete;
  OperatorServer& operator=(const OperatorServer&) = delete;

  // Binds (replacing a stale socket file, refusing a live one) and starts the thread. Throws Error.
  void start();
  // Sends what is queued (briefly), closes every connection, removes the socket file, joins.
  void stop();
  // Any thread: queue one event (a JSON object) for every "events" subscriber.
  void publish_event(std::string event_json);

  bool running() const { return running_.load(); }
  OperatorServerCounters counters() const;

 private:
  struct Impl;
  void serve();

  OperatorBackend& backend_;
  OperatorServerSettings settings_;
  std::unique_ptr<Impl> impl_;
  std::thread thread_;
  std::atomic<bool> running_{false};
};

}  // namespace pelletcell::daemon
