#pragma once
// Shared by the profile stream tests: synthetic profiles, what the codec says arrives for them,
// waiting helpers (deadlines only bound a wait; they are not speed assertions) and raw loopback
// sockets for playing a misbehaving client or server.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <random>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "core/scan/profile.h"
#include "core/scan/profile_codec.h"
#include "hal/llt_scanner/profile_source.h"

namespace pelletcell::test {

template <class Predicate>
bool wait_until(Predicate predicate, std::chrono::milliseconds deadline = std::chrono::milliseconds(5000)) {
  const auto end = std::chrono::steady_clock::now() + deadline;
  while (std::chrono::steady_clock::now() < end) {
    if (predicate()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return predicate();
}

// Random raw x/z with some "no reflection" points; counter as given.
inline Profile synthetic_profile(std::uint32_t seed, std::size_t points, std::uint32_t counter) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> raw(1, 65535);
  Profile profile;
  profile.x_raw.resize(points);
  profile.z_raw.resize(points);
  for (std::size_t i = 0; i < points; ++i) {
    profile.x_raw[i] = static_cast<std::uint16_t>(raw(rng));
    profile.z_raw[i] = (rng() % 10 == 0) ? Profile::kNoReflection : static_cast<std::uint16_t>(raw(rng));
  }
  profile.stamp.counter = counter;
  profile.stamp.shutter_open = static_cast<std::uint32_t>(rng());
  profile.stamp.encoder_or_din = static_cast<std::uint32_t>(rng());
  profile.stamp.shutter_close = static_cast<std::uint32_t>(rng());
  return profile;
}

// The truth for the stream: what the scanCONTROL buffer codec itself keeps of a profile (in
// partial_xz the timestamp block overwrites the last 4 points, as on the sensor).
inline Profile as_transmitted(const Profile& profile, ProfileTransferMode mode,
                              const ProfileScaling& scaling = {}) {
  return decode_profile(encode_profile(profile, mode), mode, profile.size(), scaling);
}

inline bool same_content(const Profile& a, const Profile& b) {
  return a.x_raw == b.x_raw && a.z_raw == b.z_raw && a.stamp.counter == b.stamp.counter &&
         a.stamp.shutter_open == b.stamp.shutter_open &&
         a.stamp.encoder_or_din == b.stamp.encoder_or_din &&
         a.stamp.shutter_close == b.stamp.shutter_close &&
         a.scaling.x_scale_mm == b.scaling.x_scale_mm && a.scaling.z_offset_mm == b.scaling.z_offset_mm;
}

inline scanner::ProfileSourceSettings sim_settings(std::uint16_t port) {
  scanner::ProfileSourceSettings settings;
  settings.driver = "sim";
  settings.address = "127.0.0.1";
  settings.port = port;
  settings.timeout_ms = 200;
  settings.reconnect_min_ms = 10;
  settings.reconnect_max_ms = 100;
  return settings;
}

inline sockaddr_in loopback(std::uint16_t port) {
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = htons(port);
  return addr;
}

// A raw TCP client socket (blocking), for clients that misbehave.
class RawClient {
 public:
  explicit RawClient(std::uint16_t port, int receive_buffer_bytes = 0) {
    fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    if (receive_buffer_bytes > 0) {
      ::setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &receive_buffer_bytes, sizeof receive_buffer_bytes);
    }
    const sockaddr_in addr = loopback(port);
    if (fd_ < 0 || ::connect(fd_, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
      throw std::runtime_error("RawClient: connect failed");
    }
  }
  ~RawClient() { ::close(fd_); }
  RawClient(const RawClient&) = delete;
  RawClient& operator=(const RawClient&) = delete;
  void send_text(const std::string& text) { ::send(fd_, text.data(), text.size(), MSG_NOSIGNAL); }
  // True if the peer closed the connection within the wait (reads and discards data).
  bool closed_by_peer(int wait_ms = 3000) {
    char buffer[4096];
    const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(wait_ms);
    while (std::chrono::steady_clock::now() < end) {
      pollfd waiting{fd_, POLLIN, 0};
      if (::poll(&waiting, 1, 50) <= 0) continue;
      const ssize_t got = ::recv(fd_, buffer, sizeof buffer, 0);
      if (got <= 0) return true;
    }
    return false;
  }

 private:
  int fd_ = -1;
};

// A TCP listener on an ephemeral loopback port whose accepted connections get whatever the
// test writes (a server that sends garbage).
class RawServer {
 public:
  RawServer() {
    fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in addr = loopback(0);
    socklen_t length = sizeof addr;
    const int one = 1;
    ::setsockopt(fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    if (fd_ < 0 || ::bind(fd_, reinterpret_cast<sockaddr*>(&addr), length) != 0 || ::listen(fd_, 8) != 0 ||
        ::getsockname(fd_, reinterpret_cast<sockaddr*>(&addr), &length) != 0) {
      throw std::runtime_error("RawServer: cannot listen");
    }
    port_ = ntohs(addr.sin_port);
  }
  ~RawServer() { ::close(fd_); }
  RawServer(const RawServer&) = delete;
  RawServer& operator=(const RawServer&) = delete;
  std::uint16_t port() const { return port_; }
  // Accepts one connection (bounded wait), writes `bytes`, closes it. False if nobody came.
  bool serve_once(const std::vector<std::uint8_t>& bytes, int wait_ms = 5000) {
    pollfd waiting{fd_, POLLIN, 0};
    if (::poll(&waiting, 1, wait_ms) <= 0) return false;
    const int client = ::accept(fd_, nullptr, nullptr);
    if (client < 0) return false;
    ::send(client, bytes.data(), bytes.size(), MSG_NOSIGNAL);
    // Half-close and drain: closing with unread input would reset the link and could discard
    // what we sent before the client read it.
    ::shutdown(client, SHUT_WR);
    char sink[256];
    pollfd readable{client, POLLIN, 0};
    while (::poll(&readable, 1, 2000) > 0 && ::recv(client, sink, sizeof sink, 0) > 0) {
    }
    ::close(client);
    return true;
  }

 private:
  int fd_ = -1;
  std::uint16_t port_ = 0;
};

}  // namespace pelletcell::test
