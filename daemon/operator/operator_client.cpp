#include "daemon/operator/operator_client.h"

#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>

#include "core/common/error.h"
#include "daemon/operator/listen_socket.h"

namespace pelletcell::daemon {

OperatorClient::OperatorClient(const std::string& socket_path) : fd_(connect_socket(socket_path)) {}

OperatorClient::~OperatorClient() {
  if (fd_ >= 0) close(fd_);
}

void OperatorClient::send_raw(std::string_view bytes) {
  while (!bytes.empty()) {
    const ssize_t n = send(fd_, bytes.data(), bytes.size(), MSG_NOSIGNAL);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw DeviceError(std::string("lost the daemon connection: ") + std::strerror(errno));
    bytes.remove_prefix(static_cast<std::size_t>(n));
  }
}

std::optional<std::string> OperatorClient::read_line(int timeout_ms) {
  using clock = std::chrono::steady_clock;
  const auto deadline = clock::now() + std::chrono::milliseconds(timeout_ms);
  while (true) {
    if (const auto newline = buffer_.find('\n'); newline != std::string::npos) {
      std::string line = buffer_.substr(0, newline);
      buffer_.erase(0, newline + 1);
      return line;
    }
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - clock::now());
    if (timeout_ms >= 0 && left.count() <= 0) return std::nullopt;
    pollfd pfd{fd_, POLLIN, 0};
    const int rc = poll(&pfd, 1, timeout_ms < 0 ? -1 : static_cast<int>(left.count()));
    if (rc < 0 && errno == EINTR) {
      // A signal (SIGINT while following events) ends the wait; the caller decides.
      return std::nullopt;
    }
    if (rc <= 0) continue;
    char chunk[8192];
    const ssize_t n = recv(fd_, chunk, sizeof chunk, 0);
    if (n < 0 && errno == EINTR) return std::nullopt;
    if (n <= 0) throw DeviceError("the daemon closed the connection");
    buffer_.append(chunk, static_cast<std::size_t>(n));
  }
}

std::optional<Reply> OperatorClient::next(int timeout_ms) {
  const auto line = read_line(timeout_ms);
  if (!line) return std::nullopt;
  return parse_reply(*line);
}

Reply OperatorClient::call(std::string_view cmd, std::string_view level, int timeout_ms) {
  const long id = next_id_++;
  send_raw(request_line(id, cmd, level));
  const std::string id_json = std::to_string(id);
  using clock = std::chrono::steady_clock;
  const auto deadline = clock::now() + std::chrono::milliseconds(timeout_ms);
  while (true) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - clock::now());
    if (left.count() <= 0) throw DeviceError("no reply to '" + std::string(cmd) + "' within " +
                                             std::to_string(timeout_ms) + " ms");
    const auto reply = next(static_cast<int>(left.count()));
    if (!reply || reply->is_event) continue;
    // A reply with id null answers no request of ours (e.g. a refused connection): report it.
    if (reply->id_json == id_json || (reply->id_json == "null" && !reply->ok)) return *reply;
  }
}

}  // namespace pelletcell::daemon
