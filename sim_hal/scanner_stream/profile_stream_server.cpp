// One poll thread does everything on the socket side: accept, read START/STOP lines, and write
// queued frames with non-blocking sends, so a client that stops reading can only ever fill the
// bounded queue (then publish() drops) and the kernel socket buffer.
#include "sim_hal/scanner_stream/profile_stream_server.h"

#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>

#include <atomic>
#include <cerrno>
#include <deque>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "core/common/error.h"
#include "hal/llt_scanner/profile_stream.h"
#include "hal/llt_scanner/socket_util.h"

namespace pelletcell::sim {

using scanner::UniqueFd;

struct ProfileStreamServer::Impl {
  std::string address;
  std::uint16_t requested_port;
  ProfileTransferMode mode;
  std::size_t capacity;

  UniqueFd listener;
  std::unique_ptr<scanner::WakeEvent> wake;
  std::thread thread;
  std::atomic<bool> running{false};
  std::atomic<std::uint16_t> bound_port{0};

  // Shared with publish(): the queue, the streaming flag and the frame sequence.
  mutable std::mutex mutex;
  std::deque<std::vector<std::uint8_t>> queue;
  bool streaming = false;
  std::uint64_t next_sequence = 0;
  std::atomic<std::uint64_t> published{0}, dropped{0}, sent{0}, accepted{0}, bad_commands{0}, rejected{0};

  // Poll thread only.
  UniqueFd client;
  std::string command_line;
  std::vector<std::uint8_t> out_frame;
  std::size_t out_offset = 0;

  void run();
  void accept_client();
  void drop_client();
  void read_commands();
  void write_frames();
  void set_streaming(bool on);
  bool has_output();
};

ProfileStreamServer::ProfileStreamServer(std::string address, std::uint16_t port,
                                         ProfileTransferMode mode, std::size_t queue_capacity)
    : impl_(std::make_unique<Impl>()) {
  impl_->address = std::move(address);
  impl_->requested_port = port;
  impl_->mode = mode;
  impl_->capacity = queue_capacity == 0 ? 1 : queue_capacity;
}

ProfileStreamServer::~ProfileStreamServer() { stop(); }

void ProfileStreamServer::start() {
  Impl& s = *impl_;
  if (s.running) return;
  const std::string where = s.address + ":" + std::to_string(s.requested_port);
  const sockaddr_in target = scanner::resolve_ipv4(s.address, s.requested_port);
  UniqueFd listener(::socket(AF_INET, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0));
  if (!listener.valid()) throw DeviceError("profile stream server: socket(): " + scanner::errno_text(errno));
  const int one = 1;
  // A restarted server must get its port back while the old connection sits in TIME_WAIT.
  ::setsockopt(listener.get(), SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  if (::bind(listener.get(), reinterpret_cast<const sockaddr*>(&target), sizeof target) != 0 ||
      ::listen(listener.get(), 4) != 0) {
    throw DeviceError("profile stream server: cannot listen on " + where + ": " +
                      scanner::errno_text(errno));
  }
  sockaddr_in bound{};
  socklen_t length = sizeof bound;
  ::getsockname(listener.get(), reinterpret_cast<sockaddr*>(&bound), &length);
  s.bound_port = ntohs(bound.sin_port);
  s.listener = std::move(listener);
  s.wake = std::make_unique<scanner::WakeEvent>();
  s.running = true;
  s.thread = std::thread([&s] { s.run(); });
}

void ProfileStreamServer::stop() {
  Impl& s = *impl_;
  if (!s.running.exchange(false)) return;
  s.wake->notify();
  if (s.thread.joinable()) s.thread.join();
  s.drop_client();
  s.listener.reset();
}

std::uint16_t ProfileStreamServer::port() const { return impl_->bound_port; }

bool ProfileStreamServer::streaming() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->streaming;
}

void ProfileStreamServer::publish(const Profile& profile) {
  Impl& s = *impl_;
  std::uint64_t sequence = 0;
  {
    std::lock_guard lock(s.mutex);
    if (!s.streaming) return;
    // The sequence advances for dropped frames too: the client sees the gap.
    sequence = s.next_sequence++;
    if (s.queue.size() >= s.capacity) {
      ++s.dropped;
      return;
    }
  }
  std::vector<std::uint8_t> frame;
  try {
    frame = scanner::encode_frame(profile, s.mode, sequence);
  } catch (const ProtocolError&) {
    ++s.rejected;  // a malformed profile must not take the capture thread down
    return;
  }
  {
    std::lock_guard lock(s.mutex);
    if (!s.streaming) return;
    if (s.queue.size() >= s.capacity) {
      ++s.dropped;
      return;
    }
    s.queue.push_back(std::move(frame));
    ++s.published;
  }
  s.wake->notify();
}

std::uint64_t ProfileStreamServer::published() const { return impl_->published; }
std::uint64_t ProfileStreamServer::dropped() const { return impl_->dropped; }
std::uint64_t ProfileStreamServer::sent() const { return impl_->sent; }
std::uint64_t ProfileStreamServer::clients_accepted() const { return impl_->accepted; }
std::uint64_t ProfileStreamServer::bad_commands() const { return impl_->bad_commands; }
std::uint64_t ProfileStreamServer::rejected() const { return impl_->rejected; }
ProfileTransferMode ProfileStreamServer::mode() const { return impl_->mode; }

std::size_t ProfileStreamServer::queued() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->queue.size();
}

void ProfileStreamServer::Impl::run() {
  while (running) {
    pollfd fds[3] = {{wake->fd(), POLLIN, 0}, {listener.get(), POLLIN, 0}, {-1, 0, 0}};
    nfds_t count = 2;
    if (client.valid()) {
      fds[2] = {client.get(), static_cast<short>(POLLIN | (has_output() ? POLLOUT : 0)), 0};
      count = 3;
    }
    if (::poll(fds, count, 200) < 0) {
      if (errno == EINTR) continue;
      break;
    }
    if (fds[0].revents & POLLIN) wake->drain();
    if (!running) break;
    if (fds[1].revents & POLLIN) accept_client();
    if (count == 3 && client.valid() && (fds[2].revents & (POLLIN | POLLHUP | POLLERR))) read_commands();
    if (client.valid()) write_frames();
  }
}

void ProfileStreamServer::Impl::accept_client() {
  UniqueFd incoming(::accept4(listener.get(), nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC));
  if (!incoming.valid()) return;
  // One streaming client at a time: a new connection replaces the old one (a restarted daemon
  // reconnects before the kernel has told us the old link is dead).
  drop_client();
  const int one = 1;
  ::setsockopt(incoming.get(), IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
  client = std::move(incoming);
  ++accepted;
}

void ProfileStreamServer::Impl::drop_client() {
  client.reset();
  command_line.clear();
  out_frame.clear();
  out_offset = 0;
  set_streaming(false);
}

void ProfileStreamServer::Impl::set_streaming(bool on) {
  std::lock_guard lock(mutex);
  streaming = on;
  if (!on) queue.clear();
}

bool ProfileStreamServer::Impl::has_output() {
  if (out_offset < out_frame.size()) return true;
  std::lock_guard lock(mutex);
  return !queue.empty();
}

void ProfileStreamServer::Impl::read_commands() {
  char buffer[256];
  const ssize_t got = ::recv(client.get(), buffer, sizeof buffer, MSG_DONTWAIT);
  if (got == 0 || (got < 0 && errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR)) {
    drop_client();
    return;
  }
  for (ssize_t i = 0; i < got; ++i) {
    if (buffer[i] != '\n') {
      command_line.push_back(buffer[i]);
      if (command_line.size() > scanner::kMaxCommandLineBytes) {
        ++bad_commands;
        drop_client();
        return;
      }
      continue;
    }
    const auto command = scanner::parse_stream_command(command_line);
    command_line.clear();
    if (!command) {
      ++bad_commands;
      drop_client();
      return;
    }
    set_streaming(*command == scanner::StreamCommand::start);
  }
}

void ProfileStreamServer::Impl::write_frames() {
  while (client.valid()) {
    if (out_offset >= out_frame.size()) {
      std::lock_guard lock(mutex);
      if (queue.empty()) return;
      out_frame = std::move(queue.front());
      queue.pop_front();
      out_offset = 0;
    }
    const ssize_t written = ::send(client.get(), out_frame.data() + out_offset,
                                   out_frame.size() - out_offset, MSG_NOSIGNAL | MSG_DONTWAIT);
    if (written < 0) {
      if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) return;
      drop_client();
      return;
    }
    out_offset += static_cast<std::size_t>(written);
    if (out_offset >= out_frame.size()) {
      ++sent;
      out_frame.clear();
      out_offset = 0;
    }
  }
}

}  // namespace pelletcell::sim
