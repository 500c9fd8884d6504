#include "daemon/operator/listen_socket.h"

#include <fcntl.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include <spdlog/spdlog.h>

#include "core/common/error.h"

namespace pelletcell::daemon {
namespace {

sockaddr_un address_of(const std::string& path) {
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  if (path.empty() || path.size() >= sizeof address.sun_path) {
    throw ConfigError("socket path '" + path + "' must be 1.." +
                      std::to_string(sizeof address.sun_path - 1) + " characters");
  }
  std::memcpy(address.sun_path, path.c_str(), path.size() + 1);
  return address;
}

std::string errno_text(int error) { return std::strerror(error); }

// A socket file that exists: live (someone accepts) -> refuse; stale -> remove.
void clear_stale_socket(const std::string& path) {
  struct stat info {};
  if (lstat(path.c_str(), &info) != 0) return;
  if (!S_ISSOCK(info.st_mode)) {
    throw Error(path + " exists and is not a socket; refusing to replace it");
  }
  const int probe = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (probe < 0) throw Error("socket(): " + errno_text(errno));
  const sockaddr_un address = address_of(path);
  const int rc = connect(probe, reinterpret_cast<const sockaddr*>(&address), sizeof address);
  const int error = errno;
  close(probe);
  if (rc == 0) {
    throw Error("another daemon is listening on " + path + "; refusing to start");
  }
  if (error != ECONNREFUSED) {
    throw Error("cannot probe existing socket " + path + ": " + errno_text(error));
  }
  spdlog::warn("removing stale operator socket {} (no daemon listening)", path);
  if (unlink(path.c_str()) != 0 && errno != ENOENT) {
    throw Error("cannot remove stale socket " + path + ": " + errno_text(errno));
  }
}

bool accepts_connections(const std::string& path) {
  const int probe = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (probe < 0) return false;
  const sockaddr_un address = address_of(path);
  const bool live = connect(probe, reinterpret_cast<const sockaddr*>(&address), sizeof address) == 0;
  close(probe);
  return live;
}

}  // namespace

void refuse_if_live(const std::string& path) {
  address_of(path);  // a path too long is a config error, whatever is there
  if (accepts_connections(path)) throw Error("another daemon is listening on " + path + "; refusing to start");
}

int open_listen_socket(const std::string& path, std::optional<gid_t> group) {
  const sockaddr_un address = address_of(path);
  clear_stale_socket(path);
  const int fd = socket(AF_UNIX, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd < 0) throw Error("socket(): " + errno_text(errno));
  // The file is created with the umask's mode; keep others out from the first instant.
  const mode_t old_mask = umask(0117);
  const int rc = bind(fd, reinterpret_cast<const sockaddr*>(&address), sizeof address);
  const int error = errno;
  umask(old_mask);
  if (rc != 0) {
    close(fd);
    throw Error("cannot bind operator socket " + path + ": " + errno_text(error));
  }
  if (chmod(path.c_str(), 0660) != 0) spdlog::warn("chmod 0660 {}: {}", path, errno_text(errno));
  if (group && chown(path.c_str(), static_cast<uid_t>(-1), *group) != 0) {
    spdlog::warn("cannot give {} to group {}: {} (only the daemon's user and root may connect)",
                 path, *group, errno_text(errno));
  }
  if (listen(fd, 16) != 0) {
    const int listen_error = errno;
    close(fd);
    unlink(path.c_str());
    throw Error("listen on " + path + ": " + errno_text(listen_error));
  }
  return fd;
}

int connect_socket(const std::string& path) {
  const sockaddr_un address = address_of(path);
  const int fd = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) throw DeviceError("socket(): " + errno_text(errno));
  if (connect(fd, reinterpret_cast<const sockaddr*>(&address), sizeof address) != 0) {
    const int error = errno;
    close(fd);
    if (error == ENOENT || error == ECONNREFUSED) {
      throw DeviceError("pelletcelld is not running (no daemon listening on " + path + ": " +
                        errno_text(error) + ")");
    }
    if (error == EACCES || error == EPERM) {
      throw DeviceError("permission denied on " + path +
                        " (join the daemon's socket group or run as its user)");
    }
    throw DeviceError("cannot connect to " + path + ": " + errno_text(error));
  }
  return fd;
}

}  // namespace pelletcell::daemon
