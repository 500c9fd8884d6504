#include "tools/pelletctl/demo_config.h"

#include <arpa/inet.h>
#include <grp.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <cerrno>
#include <cstring>
#include <set>

#include "core/common/error.h"

namespace pelletcell::cli {
namespace {

YAML::Node section(YAML::Node& root, const char* name, const std::string& source_name) {
  YAML::Node node = root[name];
  if (!node.IsMap()) throw ConfigError(source_name + ": no \"" + name + "\" section");
  return node;
}

std::uint16_t ephemeral_port(int type) {
  const int fd = socket(AF_INET, type, 0);
  if (fd < 0) throw DeviceError(std::string("demo: socket: ") + std::strerror(errno));
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = 0;
  socklen_t length = sizeof addr;
  const bool ok = bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0 &&
                  getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &length) == 0;
  const int error = errno;
  close(fd);
  if (!ok) throw DeviceError(std::string("demo: no free loopback port: ") + std::strerror(error));
  return ntohs(addr.sin_port);
}

}  // namespace

std::string demo_config_text(std::string_view yaml_text, const DemoPorts& ports, const DemoPaths& paths,
                             const std::string& source_name) {
  YAML::Node root;
  try {
    root = YAML::Load(std::string(yaml_text));
  } catch (const YAML::Exception& e) {
    throw ConfigError(source_name + ": " + e.what());
  }
  if (!root.IsMap()) throw ConfigError(source_name + ": not a cell description");
  section(root, "robot", source_name)["rsi_port"] = ports.rsi;
  section(root, "gripper", source_name)["port"] = ports.modbus;
  section(root, "scanner", source_name)["port"] = ports.scanner;
  if (ports.camera != 0) {
    YAML::Node camera = section(root, "camera", source_name);
    camera["enabled"] = true;
    camera["driver"] = "sim";
    camera["port"] = ports.camera;
  }
  YAML::Node daemon = section(root, "daemon", source_name);
  daemon["state_dir"] = paths.state_dir;
  daemon["socket"] = paths.socket_path;
  daemon["socket_group"] = paths.socket_group;
  YAML::Emitter out;
  out << root;
  return std::string("# pelletctl demo: ") + source_name + " with free ports and the run directory\n" +
         out.c_str() + "\n";
}

DemoPorts pick_free_ports() {
  std::set<std::uint16_t> taken;
  const auto distinct = [&](int type) {
    for (int attempt = 0; attempt < 20; ++attempt) {
      const std::uint16_t port = ephemeral_port(type);
      if (taken.insert(port).second) return port;
    }
    throw DeviceError("demo: the kernel keeps handing out the same port");
  };
  DemoPorts ports;
  ports.rsi = distinct(SOCK_DGRAM);
  ports.modbus = distinct(SOCK_STREAM);
  ports.scanner = distinct(SOCK_STREAM);
  ports.camera = distinct(SOCK_STREAM);
  return ports;
}

std::string own_group_name() {
  const group* g = getgrgid(getgid());
  if (!g || !g->gr_name) throw DeviceError("demo: this process's group " + std::to_string(getgid()) + " has no name");
  return g->gr_name;
}

}  // namespace pelletcell::cli
