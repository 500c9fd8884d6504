#pragma once
// The operator socket file: a Unix stream socket at a path, mode 0660, owned by the socket group.
// A socket file left by a killed daemon (nobody accepts on it) is replaced; a live one means
// another daemon runs, and we refuse to start.
#include <sys/types.h>

#include <optional>
#include <string>

namespace pelletcell::daemon {

// Throws Error when a daemon accepts connections on path (checked before the devices are
// opened, so a second daemon fails on this clear cause, not on a busy RSI port).
void refuse_if_live(const std::string& path);

// Listening fd (non-blocking, close-on-exec). Throws Error naming the path and the cause.
int open_listen_socket(const std::string& path, std::optional<gid_t> group);

// Connected fd (blocking, close-on-exec). Throws DeviceError with the cause ("no daemon is
// listening", "permission denied", ...).
int connect_socket(const std::string& path);

}  // namespace pelletcell::daemon
