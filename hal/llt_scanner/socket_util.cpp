#include "hal/llt_scanner/socket_util.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/eventfd.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>

#include "core/common/error.h"

namespace pelletcell::scanner {

void UniqueFd::reset(int fd) {
  if (fd_ >= 0) ::close(fd_);
  fd_ = fd;
}

std::string errno_text(int error_number) { return std::strerror(error_number); }

sockaddr_in resolve_ipv4(const std::string& address, std::uint16_t port) {
  sockaddr_in out{};
  out.sin_family = AF_INET;
  out.sin_port = htons(port);
  if (address.empty()) {
    out.sin_addr.s_addr = htonl(INADDR_ANY);
    return out;
  }
  if (::inet_pton(AF_INET, address.c_str(), &out.sin_addr) == 1) return out;
  addrinfo hints{};
  hints.ai_family = AF_INET;
  hints.ai_socktype = SOCK_STREAM;
  addrinfo* found = nullptr;
  const int rc = ::getaddrinfo(address.c_str(), nullptr, &hints, &found);
  if (rc != 0 || found == nullptr) {
    throw DeviceError("cannot resolve address '" + address + "': " + ::gai_strerror(rc));
  }
  out.sin_addr = reinterpret_cast<const sockaddr_in*>(found->ai_addr)->sin_addr;
  ::freeaddrinfo(found);
  return out;
}

UniqueFd connect_with_timeout(const sockaddr_in& target, double timeout_ms, std::string& error,
                              const std::function<bool()>& abandon) {
  UniqueFd fd(::socket(AF_INET, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0));
  if (!fd.valid()) {
    error = "socket(): " + errno_text(errno);
    return {};
  }
  const int one = 1;
  ::setsockopt(fd.get(), IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
  if (::connect(fd.get(), reinterpret_cast<const sockaddr*>(&target), sizeof target) == 0) return fd;
  if (errno != EINPROGRESS) {
    error = "connect(): " + errno_text(errno);
    return {};
  }
  constexpr int kSliceMs = 50;
  int left_ms = static_cast<int>(std::ceil(timeout_ms));
  while (true) {
    if (abandon && abandon()) {
      error = "connect(): abandoned";
      return {};
    }
    if (left_ms <= 0) {
      error = "connect(): timed out after " + std::to_string(static_cast<long>(timeout_ms)) + " ms";
      return {};
    }
    pollfd waiting{fd.get(), POLLOUT, 0};
    const int slice = std::min(left_ms, kSliceMs);
    const int rc = ::poll(&waiting, 1, slice);
    left_ms -= slice;
    if (rc == 0 || (rc < 0 && errno == EINTR)) continue;
    int so_error = 0;
    socklen_t length = sizeof so_error;
    if (rc < 0) so_error = errno;
    else ::getsockopt(fd.get(), SOL_SOCKET, SO_ERROR, &so_error, &length);
    if (so_error != 0) {
      error = "connect(): " + errno_text(so_error);
      return {};
    }
    return fd;
  }
}

WakeEvent::WakeEvent() : fd_(::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC)) {
  if (!fd_.valid()) throw DeviceError("eventfd(): " + errno_text(errno));
}

void WakeEvent::notify() const {
  const std::uint64_t one = 1;
  [[maybe_unused]] const auto written = ::write(fd_.get(), &one, sizeof one);
}

void WakeEvent::drain() const {
  std::uint64_t count = 0;
  [[maybe_unused]] const auto got = ::read(fd_.get(), &count, sizeof count);
}

std::int64_t monotonic_ns() {
  timespec now{};
  ::clock_gettime(CLOCK_MONOTONIC, &now);
  return static_cast<std::int64_t>(now.tv_sec) * 1'000'000'000 + now.tv_nsec;
}

}  // namespace pelletcell::scanner
