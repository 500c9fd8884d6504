#pragma once
// pelletctl demo's copy of the cell description: the same cell with free loopback ports for RSI
// (UDP, the daemon listens), Modbus, the scanner stream and the camera stream (TCP, the simulator
// listens), and the daemon's directories inside the run directory.
#include <cstdint>
#include <string>
#include <string_view>

namespace pelletcell::cli {

struct DemoPorts {
  std::uint16_t rsi = 0, modbus = 0, scanner = 0;
  std::uint16_t camera = 0;  // the simulator's camera stream (TCP); 0: the camera section is left alone
};

struct DemoPaths {
  std::string state_dir, socket_path;
  std::string socket_group;  // the demo user's own group: they need not be in the production one
};

// Pure: the YAML text with robot.rsi_port, gripper.port, scanner.port, daemon.state_dir,
// daemon.socket and daemon.socket_group replaced; with ports.camera also camera.port, and the
// camera switched on (camera.enabled true, camera.driver sim). Throws ConfigError when the text is not a cell
// description with those sections.
std::string demo_config_text(std::string_view yaml_text, const DemoPorts& ports, const DemoPaths& paths,
                             const std::string& source_name);

// Ports the kernel just handed out for port 0 on 127.0.0.1 and released: four distinct ones.
// They may be taken again before the children bind them; the caller retries on a bind failure.
DemoPorts pick_free_ports();

// The name of this process's group (what the daemon, our child, runs as).
std::string own_group_name();

}  // namespace pelletcell::cli
