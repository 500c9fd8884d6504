// Names, settings (from the cell config, and their checks) and the blocking wrapper of submit().
#include "hal/gripper_io/gripper_io.h"

#include <algorithm>
#include <cmath>

#include "core/common/error.h"

namespace pelletcell::gripper {
namespace {

void require(bool condition, const std::string& message) {
  if (!condition) throw ConfigError("gripper I/O: " + message);
}

void check_address(int address, const char* what, bool required) {
  if (address < 0 && !required) return;
  require(address >= 0 && address <= 65535,
          std::string(what) + " address " + std::to_string(address) + " is not in [0, 65535]");
}

}  // namespace

const char* to_string(GripperTool tool) {
  switch (tool) {
    case GripperTool::vacuum: return "vacuum";
    case GripperTool::two_finger: return "two_finger";
  }
  return "unknown";
}

const char* to_string(GripperLinkState state) {
  switch (state) {
    case GripperLinkState::unconfigured: return "unconfigured";
    case GripperLinkState::inactive: return "inactive";
    case GripperLinkState::connecting: return "connecting";
    case GripperLinkState::connected: return "connected";
    case GripperLinkState::reconnecting: return "reconnecting";
    case GripperLinkState::faulted: return "faulted";
  }
  return "unknown";
}

const char* to_string(GripperCommand command) {
  switch (command) {
    case GripperCommand::vacuum_on: return "vacuum_on";
    case GripperCommand::vacuum_off: return "vacuum_off";
    case GripperCommand::blow_off: return "blow_off";
    case GripperCommand::open: return "open";
    case GripperCommand::close: return "close";
    case GripperCommand::refresh: return "refresh";
  }
  return "unknown";
}

GripperTool parse_tool(const std::string& name) {
  if (name == "vacuum") return GripperTool::vacuum;
  if (name == "two_finger") return GripperTool::two_finger;
  throw ConfigError("gripper.tool: '" + name + "' is not vacuum or two_finger");
}

GripperIoSettings settings_from(const GripperIoMap& map) {
  GripperIoSettings settings;
  settings.map = map;
  settings.tool = parse_tool(map.tool);
  return settings;
}

// As in config/sim-cell.yaml: register -1 or time 0 leaves the coupler's watchdog alone.
bool watchdog_enabled(const GripperIoMap& m) { return m.watchdog_register >= 0 && m.watchdog_time_ms > 0; }

void check_settings(const GripperIoSettings& s) {
  const GripperIoMap& m = s.map;
  require(!m.address.empty(), "address is empty");
  require(m.port != 0, "port 0 is not a device port");
  require((m.unit_id >= 0 && m.unit_id <= 247) || m.unit_id == 255,
          "unit_id " + std::to_string(m.unit_id) + " is not in [0, 247] or 255");
  require(m.timeout_ms > 0 && m.timeout_ms <= 60000, "timeout_ms must be in (0, 60000]");
  require(s.poll_interval_ms > 0, "poll_interval_ms must be positive");
  require(s.backoff_initial_ms > 0 && s.backoff_max_ms >= s.backoff_initial_ms,
          "backoff must be positive and backoff_max_ms >= backoff_initial_ms");
  require(s.blow_pulse_ms >= 0 && s.blow_pulse_ms <= 10000, "blow_pulse_ms must be in [0, 10000]");
  const bool vacuum = s.tool == GripperTool::vacuum;
  check_address(m.coil_vacuum_on, "coil vacuum_on", vacuum);
  check_address(m.coil_blow_off, "coil blow_off", vacuum);
  check_address(m.coil_open, "coil open", !vacuum);
  check_address(m.coil_close, "coil close", !vacuum);
  check_address(m.input_vacuum_ok, "discrete input vacuum_ok", false);
  check_address(m.input_part_present, "discrete input part_present", false);
  check_address(m.input_open_reached, "discrete input open_reached", false);
  check_address(m.input_closed_reached, "discrete input closed_reached", false);
  check_address(m.register_vacuum_mbar, "input register vacuum_mbar", false);
  for (std::size_t t = 0; t < m.input_tube_mouth.size(); ++t) {
    check_address(m.input_tube_mouth[t], ("discrete input tube_mouth[" + std::to_string(t) + "]").c_str(), true);
    for (std::size_t u = 0; u < t; ++u) {
      require(m.input_tube_mouth[u] != m.input_tube_mouth[t],
              "discrete input " + std::to_string(m.input_tube_mouth[t]) + " is both tube_mouth[" + std::to_string(u) +
                  "] and tube_mouth[" + std::to_string(t) + "]");
    }
  }
  if (!m.input_tube_mouth.empty()) {
    const auto [lo, hi] = std::minmax_element(m.input_tube_mouth.begin(), m.input_tube_mouth.end());
    require(*hi - *lo < 2000, "discrete inputs tube_mouth span " + std::to_string(*lo) + ".." + std::to_string(*hi) +
                                  ": more than one Modbus read (2000 bits)");
  }
  check_address(m.watchdog_register, "holding register watchdog", false);
  require(m.watchdog_time_ms >= 0, "watchdog_time_ms must not be negative");
  if (watchdog_enabled(m)) {
    require(m.watchdog_unit_ms > 0, "watchdog_unit_ms must be positive");
    require(std::ceil(m.watchdog_time_ms / m.watchdog_unit_ms) <= 65535,
            "watchdog_time_ms does not fit the register (65535 counts)");
    require(m.watchdog_time_ms > s.poll_interval_ms * 3,
            "watchdog_time_ms must exceed three poll intervals, or the polls cannot keep it alive");
  }
  if (vacuum) {
    require(m.input_vacuum_ok >= 0 || m.register_vacuum_mbar >= 0,
            "a vacuum tool needs the vacuum_ok input or the vacuum_mbar register");
  }
}

GripperResult GripperIo::execute(GripperCommand command, std::chrono::milliseconds timeout) {
  auto future = submit(command);
  if (future.wait_for(timeout) != std::future_status::ready) {
    GripperResult late;
    late.error = std::string("gripper I/O: ") + to_string(command) + " got no answer from the driver within " +
                 std::to_string(timeout.count()) + " ms";
    late.status = status();
    return late;
  }
  return future.get();
}

}  // namespace pelletcell::gripper
