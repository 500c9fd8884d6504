#pragma once
// Our own implementation of the systemd notify protocol: one datagram per message to the
// AF_UNIX socket named by $NOTIFY_SOCKET ('@' = abstract namespace). Without $NOTIFY_SOCKET
// every send is a no-op, so the daemon runs the same outside systemd.
#include <chrono>
#include <optional>
#include <string>
#include <string_view>

namespace pelletcell::daemon {

class Notifier {
 public:
  Notifier() = default;                         // disabled
  explicit Notifier(std::string socket_path);   // "" disabled; "@name" abstract
  static Notifier from_environment();           // $NOTIFY_SOCKET

  bool enabled() const { return !path_.empty(); }
  const std::string& path() const { return path_; }
  // Thread-safe; never throws. False when the message could not be sent.
  bool send(std::string_view message) const noexcept;

 private:
  std::string path_;
};

// STATUS= text must be one line; newlines would start a new assignment.
std::string status_message(std::string_view text);

// The watchdog timeout systemd gave us ($WATCHDOG_USEC, for us when $WATCHDOG_PID is unset or
// our pid); nullopt when the watchdog is off or the values are malformed.
std::optional<std::chrono::microseconds> watchdog_timeout_from_environment();
// Pure form, for tests: values as found in the environment (nullptr = unset).
std::optional<std::chrono::microseconds> parse_watchdog_timeout(const char* usec, const char* pid,
                                                                long own_pid);

}  // namespace pelletcell::daemon
