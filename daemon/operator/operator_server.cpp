#include "daemon/operator/operator_server.h"

#include <poll.h>
#include <sys/eventfd.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <mutex>
#include <vector>

#include <spdlog/spdlog.h>

#include "core/common/error.h"
#include "daemon/operator/line_framer.h"
#include "daemon/operator/listen_socket.h"
#include "daemon/operator/peer_policy.h"
#include "daemon/operator/request.h"

namespace pelletcell::daemon {

struct OperatorServer::Impl {
  struct Client {
    int fd = -1;
    PeerIdentity peer;
    LineFramer framer;
    std::string out;
    bool subscribed = false;
    bool closed = false;
    explicit Client(std::size_t max_line) : framer(max_line) {}
  };

  int listen_fd = -1;
  int wake_fd = -1;
  ino_t socket_inode = 0;
  std::vector<std::unique_ptr<Client>> clients;  // server thread only

  mutable std::mutex mutex;  // guards what other threads touch: the queue, the flag, counters
  std::vector<std::string> pending_events;
  bool stop_requested = false;
  OperatorServerCounters counters;

  void wake() const {
    const std::uint64_t one = 1;
    [[maybe_unused]] const auto n = write(wake_fd, &one, sizeof one);
  }
  void count(std::uint64_t OperatorServerCounters::*field) {
    const std::lock_guard lock(mutex);
    ++(counters.*field);
  }
};

namespace {

void close_fd(int& fd) {
  if (fd >= 0) close(fd);
  fd = -1;
}

// Writes what the socket takes now; false when the peer is gone.
bool flush_some(int fd, std::string& out) {
  while (!out.empty()) {
    const ssize_t n = send(fd, out.data(), out.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
    if (n > 0) {
      out.erase(0, static_cast<std::size_t>(n));
      continue;
    }
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) return true;
    if (n < 0 && errno == EINTR) continue;
    return false;
  }
  return true;
}

std::string quoted(std::string_view text) {
  std::string out = "\"";
  for (const char c : text) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

}  // namespace

OperatorServer::OperatorServer(OperatorBackend& backend, OperatorServerSettings settings)
    : backend_(backend), settings_(std::move(settings)), impl_(std::make_unique<Impl>()) {}

OperatorServer::~OperatorServer() { stop(); }

void OperatorServer::start() {
  if (running_) return;
  impl_->listen_fd = open_listen_socket(settings_.socket_path, settings_.socket_group);
  struct stat info {};
  if (stat(settings_.socket_path.c_str(), &info) == 0) impl_->socket_inode = info.st_ino;
  impl_->wake_fd = eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
  if (impl_->wake_fd < 0) {
    close_fd(impl_->listen_fd);
    throw Error(std::string("eventfd: ") + std::strerror(errno));
  }
  impl_->stop_requested = false;
  running_ = true;
  thread_ = std::thread([this] { serve(); });
  spdlog::info("operator socket listening on {}", settings_.socket_path);
}

void OperatorServer::stop() {
  if (!running_.exchange(false)) return;
  {
    const std::lock_guard lock(impl_->mutex);
    impl_->stop_requested = true;
  }
  impl_->wake();
  if (thread_.joinable()) thread_.join();
  for (auto& client : impl_->clients) close_fd(client->fd);
  impl_->clients.clear();
  close_fd(impl_->listen_fd);
  close_fd(impl_->wake_fd);
  // Remove the file only if it is still ours (a successor may have replaced it).
  struct stat info {};
  if (stat(settings_.socket_path.c_str(), &info) == 0 && info.st_ino == impl_->socket_inode) {
    unlink(settings_.socket_path.c_str());
  }
  spdlog::info("operator socket {} closed", settings_.socket_path);
}

void OperatorServer::publish_event(std::string event_json) {
  if (!running_) return;
  {
    const std::lock_guard lock(impl_->mutex);
    impl_->pending_events.push_back(std::move(event_json));
    ++impl_->counters.events_published;
  }
  impl_->wake();
}

OperatorServerCounters OperatorServer::counters() const {
  const std::lock_guard lock(impl_->mutex);
  return impl_->counters;
}

namespace {

std::string result_of(OperatorBackend& backend, const Request& request) {
  const std::string& cmd = request.cmd;
  if (cmd == "status") return reply_ok(request.id_json, backend.status_json());
  if (cmd == "stats") return reply_ok(request.id_json, backend.stats_json());
  if (cmd == "tubes") return reply_ok(request.id_json, backend.tubes_json());
  if (cmd == "log_level") {
    const std::string why = backend.set_log_level(request.level);
    return why.empty() ? reply_ok(request.id_json, "{\"level\":" + quoted(request.level) + "}")
                       : reply_error(request.id_json, why);
  }
  const std::string why = backend.command(cmd);
  return why.empty() ? reply_ok(request.id_json, "{\"accepted\":" + quoted(cmd) + "}")
                     : reply_error(request.id_json, cmd + " refused: " + why);
}

}  // namespace

void OperatorServer::serve() {
  Impl& s = *impl_;
  std::vector<pollfd> fds;
  std::vector<FramedLine> lines;
  char buffer[16384];

  const auto handle_line = [&](Impl::Client& client, const FramedLine& line) {
    if (line.oversized) {
      s.count(&OperatorServerCounters::bad_requests);
      client.out += reply_error("null", "request line longer than " + std::to_string(settings_.max_line) +
                                            " bytes; discarded");
      return;
    }
    if (line.text.find_first_not_of(" \t") == std::string::npos) return;
    const ParsedRequest parsed = parse_request(line.text);
    if (!parsed.request) {
      s.count(&OperatorServerCounters::bad_requests);
      client.out += reply_error(parsed.id_json, parsed.error);
      return;
    }
    s.count(&OperatorServerCounters::requests);
    if (parsed.request->cmd == "events") {
      client.subscribed = true;
      client.out += reply_ok(parsed.request->id_json, "{\"streaming\":true}");
      return;
    }
    try {
      client.out += result_of(backend_, *parsed.request);
    } catch (const std::exception& e) {
      client.out += reply_error(parsed.request->id_json, e.what());
    }
  };

  const auto accept_clients = [&] {
    while (true) {
      const int fd = accept4(s.listen_fd, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
      if (fd < 0) return;
      s.count(&OperatorServerCounters::connections);
      const auto peer = peer_of(fd);
      const auto groups = peer ? groups_of_user(peer->uid, peer->gid) : std::vector<gid_t>{};
      if (!peer || !peer_allowed(*peer, geteuid(), settings_.socket_group, groups)) {
        s.count(&OperatorServerCounters::refused_peers);
        spdlog::warn("operator socket: refused peer uid {} pid {} (not root, our user or in the socket group)",
                     peer ? peer->uid : -1, peer ? peer->pid : -1);
        std::string refusal = reply_error("null", "permission denied: uid " +
                                                      std::to_string(peer ? peer->uid : -1) +
                                                      " is not allowed on this socket");
        flush_some(fd, refusal);
        close(fd);
        continue;
      }
      if (s.clients.size() >= settings_.max_clients) {
        std::string busy = reply_error("null", "too many operator connections");
        flush_some(fd, busy);
        close(fd);
        continue;
      }
      auto client = std::make_unique<Impl::Client>(settings_.max_line);
      client->fd = fd;
      client->peer = *peer;
      spdlog::debug("operator client connected: uid {} pid {}", peer->uid, peer->pid);
      s.clients.push_back(std::move(client));
    }
  };

  const auto read_client = [&](Impl::Client& client) {
    while (true) {
      const ssize_t n = recv(client.fd, buffer, sizeof buffer, MSG_DONTWAIT);
      if (n > 0) {
        lines.clear();
        client.framer.feed(std::string_view(buffer, static_cast<std::size_t>(n)), lines);
        for (const auto& line : lines) handle_line(client, line);
        continue;
      }
      if (n < 0 && errno == EINTR) continue;
      if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) return;
      client.closed = true;  // 0: peer closed; other errors: gone
      return;
    }
  };

  while (true) {
    fds.clear();
    fds.push_back({s.wake_fd, POLLIN, 0});
    fds.push_back({s.listen_fd, POLLIN, 0});
    for (const auto& client : s.clients) {
      fds.push_back({client->fd, static_cast<short>(POLLIN | (client->out.empty() ? 0 : POLLOUT)), 0});
    }
    if (poll(fds.data(), fds.size(), -1) < 0 && errno != EINTR) {
      spdlog::error("operator socket poll: {}", std::strerror(errno));
      break;
    }
    std::vector<std::string> events;
    bool stopping = false;
    if (fds[0].revents & POLLIN) {
      std::uint64_t value = 0;
      [[maybe_unused]] const auto n = read(s.wake_fd, &value, sizeof value);
      const std::lock_guard lock(s.mutex);
      events.swap(s.pending_events);
      stopping = s.stop_requested;
    }
    for (const auto& event : events) {
      const std::string line = event_line(event);
      for (auto& client : s.clients) {
        if (client->subscribed) client->out += line;
      }
    }
    if (fds[1].revents & POLLIN) accept_clients();
    for (std::size_t i = 0; i < s.clients.size(); ++i) {
      auto& client = *s.clients[i];
      const short revents = (i + 2 < fds.size() && fds[i + 2].fd == client.fd) ? fds[i + 2].revents : 0;
      if (revents & POLLIN) read_client(client);
      if (revents & (POLLERR | POLLNVAL)) client.closed = true;
      // Flush even after the peer's EOF: a client may half-close once it has sent its request.
      if (!flush_some(client.fd, client.out)) client.closed = true;
      if (revents & POLLHUP && !(revents & POLLIN)) client.closed = true;
      if (client.out.size() > settings_.max_queued_bytes) {
        spdlog::warn("operator socket: dropping client pid {} ({} bytes unread)", client.peer.pid,
                     client.out.size());
        s.count(&OperatorServerCounters::slow_clients_dropped);
        client.closed = true;
      }
    }
    std::erase_if(s.clients, [](const std::unique_ptr<Impl::Client>& client) {
      if (client->closed) close(client->fd);
      return client->closed;
    });
    if (stopping) break;
  }
}

}  // namespace pelletcell::daemon
