#include "daemon/notify/sd_notify.h"

#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <charconv>
#include <cstdlib>
#include <cstring>

namespace pelletcell::daemon {

Notifier::Notifier(std::string socket_path) : path_(std::move(socket_path)) {}

Notifier Notifier::from_environment() {
  const char* path = std::getenv("NOTIFY_SOCKET");
  return Notifier(path ? path : "");
}

bool Notifier::send(std::string_view message) const noexcept {
  if (path_.empty()) return false;
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  if (path_.size() >= sizeof address.sun_path) return false;
  std::memcpy(address.sun_path, path_.data(), path_.size());
  socklen_t length = static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + path_.size());
  if (path_[0] == '@') {
    address.sun_path[0] = '\0';  // abstract: no terminating NUL, length counts the name only
  } else {
    ++length;
  }
  const int fd = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return false;
  const ssize_t n = sendto(fd, message.data(), message.size(), MSG_NOSIGNAL,
                           reinterpret_cast<const sockaddr*>(&address), length);
  close(fd);
  return n == static_cast<ssize_t>(message.size());
}

std::string status_message(std::string_view text) {
  std::string out = "STATUS=";
  for (const char c : text) out += (c == '\n' || c == '\r') ? ' ' : c;
  return out;
}

std::optional<std::chrono::microseconds> parse_watchdog_timeout(const char* usec, const char* pid,
                                                                long own_pid) {
  const auto parse = [](const char* text, long long& value) {
    const char* end = text + std::strlen(text);
    const auto [ptr, ec] = std::from_chars(text, end, value);
    return ec == std::errc() && ptr == end && ptr != text;
  };
  if (usec == nullptr) return std::nullopt;
  long long micros = 0;
  if (!parse(usec, micros) || micros <= 0) return std::nullopt;
  if (pid != nullptr) {
    long long for_pid = 0;
    if (!parse(pid, for_pid) || for_pid != own_pid) return std::nullopt;
  }
  return std::chrono::microseconds(micros);
}

std::optional<std::chrono::microseconds> watchdog_timeout_from_environment() {
  return parse_watchdog_timeout(std::getenv("WATCHDOG_USEC"), std::getenv("WATCHDOG_PID"),
                                static_cast<long>(getpid()));
}

}  // namespace pelletcell::daemon
