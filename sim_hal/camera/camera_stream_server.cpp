// One poll thread: accept, read command lines, render and send. Rendering happens on this
// thread, so a slow render delays the next frame, never the world thread that owns the pile.
#include "sim_hal/camera/camera_stream_server.h"

#include <arpa/inet.h>
#include <poll.h>
#include <sys/socket.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <mutex>
#include <thread>
#include <vector>

#include "core/common/error.h"
#include "hal/camera/camera_stream.h"
#include "hal/llt_scanner/socket_util.h"

namespace pelletcell::sim {
namespace {

using scanner::UniqueFd;

constexpr std::int64_t kSendTimeoutNs = 2'000'000'000;
constexpr std::size_t kMaxClients = 8;

struct Client {
  UniqueFd fd;
  std::string line;
  bool streaming = false;
};

// Whole buffer or false (error, peer gone, or not taken within the send timeout).
bool send_all(int fd, const std::vector<std::uint8_t>& bytes) {
  std::size_t done = 0;
  const std::int64_t deadline = scanner::monotonic_ns() + kSendTimeoutNs;
  while (done < bytes.size()) {
    const ssize_t sent = ::send(fd, bytes.data() + done, bytes.size() - done, MSG_NOSIGNAL | MSG_DONTWAIT);
    if (sent > 0) {
      done += static_cast<std::size_t>(sent);
      continue;
    }
    if (sent < 0 && errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) return false;
    const std::int64_t left_ms = (deadline - scanner::monotonic_ns()) / 1'000'000;
    if (left_ms <= 0) return false;
    pollfd waiting{fd, POLLOUT, 0};
    ::poll(&waiting, 1, static_cast<int>(std::min<std::int64_t>(left_ms, 100)));
  }
  return true;
}

}  // namespace

struct CameraStreamServer::Impl {
  std::string address;
  std::uint16_t requested_port;
  double frame_rate_hz;
  RenderFn render;
  UniqueFd listener;
  std::unique_ptr<scanner::WakeEvent> wake;
  std::thread thread;
  std::atomic<bool> running{false};
  std::atomic<std::uint16_t> bound_port{0};
  std::atomic<std::size_t> client_count{0};
  std::atomic<bool> any_streaming{false};
  std::atomic<std::uint64_t> rendered{0}, sent{0}, dropped{0}, bad_commands{0};
  std::uint64_t counter = 0;  // server thread only
  std::vector<Client> clients;

  void run();
  void accept_client();
  bool read_commands(Client& client);  // false: drop the client
  std::optional<std::vector<std::uint8_t>> render_frame();
};

std::optional<std::vector<std::uint8_t>> CameraStreamServer::Impl::render_frame() {
  try {
    camera::CameraFrame frame = render();
    frame.counter = ++counter;
    frame.capture_ns = scanner::monotonic_ns();
    rendered.fetch_add(1);
    return camera::encode_frame(frame);
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

void CameraStreamServer::Impl::accept_client() {
  UniqueFd fd(::accept4(listener.get(), nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC));
  if (!fd.valid()) return;
  if (clients.size() >= kMaxClients) {
    dropped.fetch_add(1);
    return;
  }
  clients.push_back(Client{std::move(fd), {}, false});
}

bool CameraStreamServer::Impl::read_commands(Client& client) {
  char buffer[256];
  while (true) {
    const ssize_t got = ::recv(client.fd.get(), buffer, sizeof buffer, MSG_DONTWAIT);
    if (got == 0) return false;
    if (got < 0) return errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR;
    for (ssize_t i = 0; i < got; ++i) {
      if (buffer[i] != '\n') {
        client.line.push_back(buffer[i]);
        if (client.line.size() > camera::kMaxCommandLineBytes) {
          bad_commands.fetch_add(1);
          return false;
        }
        continue;
      }
      const auto command = camera::parse_camera_command(client.line);
      client.line.clear();
      if (!command) {
        bad_commands.fetch_add(1);
        return false;
      }
      if (*command == camera::CameraCommand::start) client.streaming = true;
      if (*command == camera::CameraCommand::stop) client.streaming = false;
      if (*command == camera::CameraCommand::grab) {
        const auto bytes = render_frame();
        if (!bytes || !send_all(client.fd.get(), *bytes)) return false;
        sent.fetch_add(1);
      }
    }
  }
}

void CameraStreamServer::Impl::run() {
  const auto period_ns = static_cast<std::int64_t>(1e9 / frame_rate_hz);
  std::int64_t next_stream_ns = 0;
  while (running.load()) {
    std::vector<pollfd> fds{{listener.get(), POLLIN, 0}, {wake->fd(), POLLIN, 0}};
    for (const Client& c : clients) fds.push_back({c.fd.get(), POLLIN, 0});
    int timeout_ms = 200;
    if (any_streaming.load()) {
      timeout_ms = static_cast<int>(std::clamp<std::int64_t>((next_stream_ns - scanner::monotonic_ns()) / 1'000'000, 0, 200));
    }
    if (::poll(fds.data(), fds.size(), timeout_ms) < 0 && errno != EINTR) break;
    if (fds[1].revents) wake->drain();
    std::vector<bool> keep(clients.size(), true);
    for (std::size_t i = 0; i < clients.size(); ++i) {
      if (fds[i + 2].revents) keep[i] = read_commands(clients[i]);
    }
    const bool streaming_now =
        std::any_of(clients.begin(), clients.end(), [](const Client& c) { return c.streaming; });
    if (streaming_now && !any_streaming.load()) next_stream_ns = scanner::monotonic_ns();
    if (streaming_now && scanner::monotonic_ns() >= next_stream_ns) {
      next_stream_ns += period_ns;
      next_stream_ns = std::max(next_stream_ns, scanner::monotonic_ns() - period_ns);  // no burst after a stall
      const auto bytes = render_frame();
      for (std::size_t i = 0; i < clients.size(); ++i) {
        if (!clients[i].streaming || !keep[i]) continue;
        keep[i] = bytes && send_all(clients[i].fd.get(), *bytes);
        if (keep[i]) sent.fetch_add(1);
      }
    }
    for (std::size_t i = clients.size(); i-- > 0;) {
      if (keep[i]) continue;
      // Counted before the close: a client that sees its link end must find itself counted.
      dropped.fetch_add(1);
      clients.erase(clients.begin() + static_cast<std::ptrdiff_t>(i));
    }
    any_streaming.store(std::any_of(clients.begin(), clients.end(), [](const Client& c) { return c.streaming; }));
    if (fds[0].revents) accept_client();
    client_count.store(clients.size());
  }
  clients.clear();
  client_count.store(0);
  any_streaming.store(false);
}

CameraStreamServer::CameraStreamServer(std::string address, std::uint16_t port, double frame_rate_hz, RenderFn render)
    : impl_(std::make_unique<Impl>()) {
  if (!(frame_rate_hz > 0)) throw ConfigError("camera stream server: frame rate must be > 0");
  if (!render) throw ConfigError("camera stream server: no renderer");
  impl_->address = std::move(address);
  impl_->requested_port = port;
  impl_->frame_rate_hz = frame_rate_hz;
  impl_->render = std::move(render);
}

CameraStreamServer::~CameraStreamServer() { stop(); }

void CameraStreamServer::start() {
  Impl& s = *impl_;
  if (s.running.load()) return;
  const std::string where = s.address + ":" + std::to_string(s.requested_port);
  const sockaddr_in target = scanner::resolve_ipv4(s.address, s.requested_port);
  UniqueFd listener(::socket(AF_INET, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0));
  if (!listener.valid()) throw DeviceError("camera stream server: socket(): " + scanner::errno_text(errno));
  const int one = 1;
  // A restarted server must get its port back while the old connection sits in TIME_WAIT.
  ::setsockopt(listener.get(), SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  if (::bind(listener.get(), reinterpret_cast<const sockaddr*>(&target), sizeof target) != 0 ||
      ::listen(listener.get(), 4) != 0) {
    throw DeviceError("camera stream server: cannot listen on " + where + ": " + scanner::errno_text(errno));
  }
  sockaddr_in bound{};
  socklen_t length = sizeof bound;
  ::getsockname(listener.get(), reinterpret_cast<sockaddr*>(&bound), &length);
  s.bound_port.store(ntohs(bound.sin_port));
  s.listener = std::move(listener);
  s.wake = std::make_unique<scanner::WakeEvent>();
  s.running.store(true);
  s.thread = std::thread([&s] { s.run(); });
}

void CameraStreamServer::stop() {
  Impl& s = *impl_;
  if (!s.running.exchange(false)) return;
  s.wake->notify();
  if (s.thread.joinable()) s.thread.join();
  s.listener.reset();
}

std::uint16_t CameraStreamServer::port() const { return impl_->bound_port.load(); }
bool CameraStreamServer::running() const { return impl_->running.load(); }
std::size_t CameraStreamServer::clients() const { return impl_->client_count.load(); }
bool CameraStreamServer::streaming() const { return impl_->any_streaming.load(); }
std::uint64_t CameraStreamServer::frames_rendered() const { return impl_->rendered.load(); }
std::uint64_t CameraStreamServer::frames_sent() const { return impl_->sent.load(); }
std::uint64_t CameraStreamServer::clients_dropped() const { return impl_->dropped.load(); }
std::uint64_t CameraStreamServer::bad_commands() const { return impl_->bad_commands.load(); }

}  // namespace pelletcell::sim
