#pragma once
// Who may talk to the operator socket: root, the daemon's own user, or a member of the socket's
// group (primary or supplementary). The kernel vouches for the peer's uid/gid (SO_PEERCRED);
// its supplementary groups come from the group database for that uid.
#include <sys/types.h>

#include <optional>
#include <span>
#include <string>
#include <vector>

namespace pelletcell::daemon {

struct PeerIdentity {
  pid_t pid = 0;
  uid_t uid = 0;
  gid_t gid = 0;
};

// Pure decision; peer_groups are the peer's supplementary groups.
bool peer_allowed(const PeerIdentity& peer, uid_t daemon_uid, std::optional<gid_t> socket_group,
                  std::span<const gid_t> peer_groups);

// The groups of uid according to the group database (getgrouplist), primary included; empty
// when the uid has no passwd entry.
std::vector<gid_t> groups_of_user(uid_t uid, gid_t primary_gid);

// SO_PEERCRED of a connected Unix socket; nullopt if the kernel does not say.
std::optional<PeerIdentity> peer_of(int fd);

// The gid of a group name; nullopt when there is no such group.
std::optional<gid_t> group_id(const std::string& name);

}  // namespace pelletcell::daemon
