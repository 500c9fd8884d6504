#include "daemon/operator/peer_policy.h"

#include <grp.h>
#include <pwd.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>

namespace pelletcell::daemon {

bool peer_allowed(const PeerIdentity& peer, uid_t daemon_uid, std::optional<gid_t> socket_group,
                  std::span<const gid_t> peer_groups) {
  if (peer.uid == 0 || peer.uid == daemon_uid) return true;
  if (!socket_group) return false;
  if (peer.gid == *socket_group) return true;
  return std::find(peer_groups.begin(), peer_groups.end(), *socket_group) != peer_groups.end();
}

std::vector<gid_t> groups_of_user(uid_t uid, gid_t primary_gid) {
  std::vector<char> buffer(16384);
  passwd entry{};
  passwd* found = nullptr;
  if (getpwuid_r(uid, &entry, buffer.data(), buffer.size(), &found) != 0 || found == nullptr) return {};
  int count = 64;
  std::vector<gid_t> groups(static_cast<std::size_t>(count));
  while (getgrouplist(entry.pw_name, primary_gid, groups.data(), &count) == -1) {
    groups.resize(static_cast<std::size_t>(count) + 16);
    count = static_cast<int>(groups.size());
  }
  groups.resize(static_cast<std::size_t>(count));
  return groups;
}

std::optional<PeerIdentity> peer_of(int fd) {
  ucred cred{};
  socklen_t length = sizeof cred;
  if (getsockopt(fd, SOL_SOCKET, SO_PEERCRED, &cred, &length) != 0 || length != sizeof cred) {
    return std::nullopt;
  }
  return PeerIdentity{cred.pid, cred.uid, cred.gid};
}

std::optional<gid_t> group_id(const std::string& name) {
  std::vector<char> buffer(16384);
  group entry{};
  group* found = nullptr;
  if (getgrnam_r(name.c_str(), &entry, buffer.data(), buffer.size(), &found) != 0 || found == nullptr) {
    return std::nullopt;
  }
  return found->gr_gid;
}

}  // namespace pelletcell::daemon
