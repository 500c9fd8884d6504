#pragma once
// A client of the operator socket (pelletctl, pelletctl demo, tests): one connection, requests
// with increasing ids, replies matched by id, and the event stream.
#include <optional>
#include <string>
#include <string_view>

#include "daemon/operator/request.h"

namespace pelletcell::daemon {

class OperatorClient {
 public:
  // Throws DeviceError with the cause (daemon not running, permission denied).
  explicit OperatorClient(const std::string& socket_path);
  ~OperatorClient();
  OperatorClient(const OperatorClient&) = delete;
  OperatorClient& operator=(const OperatorClient&) = delete;

  // Sends one request and waits (up to timeout_ms) for its reply; events that arrive meanwhile
  // are skipped. Throws DeviceError (connection lost, timeout) or ProtocolError.
  Reply call(std::string_view cmd, std::string_view level = {}, int timeout_ms = 10000);
  // The next line from the daemon as a Reply (events: is_event); nullopt on timeout.
  // Throws DeviceError when the daemon closed the connection.
  std::optional<Reply> next(int timeout_ms);
  // Raw line exchange for tests of the server's error handling.
  void send_raw(std::string_view bytes);
  std::optional<std::string> read_line(int timeout_ms);

 private:
  int fd_ = -1;
  long next_id_ = 1;
  std::string buffer_;
};

}  // namespace pelletcell::daemon
