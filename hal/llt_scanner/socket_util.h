#pragma once
// Small POSIX socket helpers shared by the profile stream client (hal) and server (sim_hal).
#include <netinet/in.h>

#include <cstdint>
#include <functional>
#include <string>
#include <utility>

namespace pelletcell::scanner {

// Owns one file descriptor; closes it on destruction.
class UniqueFd {
 public:
  UniqueFd() = default;
  explicit UniqueFd(int fd) : fd_(fd) {}
  ~UniqueFd() { reset(); }
  UniqueFd(UniqueFd&& other) noexcept : fd_(std::exchange(other.fd_, -1)) {}
  UniqueFd& operator=(UniqueFd&& other) noexcept {
    if (this != &other) reset(std::exchange(other.fd_, -1));
    return *this;
  }
  UniqueFd(const UniqueFd&) = delete;
  UniqueFd& operator=(const UniqueFd&) = delete;

  int get() const { return fd_; }
  bool valid() const { return fd_ >= 0; }
  void reset(int fd = -1);

 private:
  int fd_ = -1;
};

// IPv4 address (dotted or a host name) + port; DeviceError naming it if it does not resolve.
sockaddr_in resolve_ipv4(const std::string& address, std::uint16_t port);

// Non-blocking connect bounded by timeout_ms; returns an invalid fd and sets `error` on failure.
// `abandon`, checked every 50 ms while waiting, ends the attempt early (deactivation).
// The returned socket is non-blocking with TCP_NODELAY.
UniqueFd connect_with_timeout(const sockaddr_in& target, double timeout_ms, std::string& error,
                              const std::function<bool()>& abandon = {});

// An eventfd used to wake a poll() loop from another thread.
class WakeEvent {
 public:
  WakeEvent();  // DeviceError if the eventfd cannot be created
  int fd() const { return fd_.get(); }
  void notify() const;
  void drain() const;

 private:
  UniqueFd fd_;
};

std::int64_t monotonic_ns();  // CLOCK_MONOTONIC
std::string errno_text(int error_number);

}  // namespace pelletcell::scanner
