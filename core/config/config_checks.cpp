// Cross-field checks. Each names the key that is most likely wrong and quotes the other one.
#include "core/config/config_checks.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

namespace pelletcell::config_detail {
namespace {

constexpr double kMaxModbusAddress = 65535;

std::string fmt(double value) {
  return format_number(value);
}

void require_increasing(const SourceMap& source, const std::string& section, const char* axis,
                        double min_value, double max_value, const char* what = "") {
  if (min_value < max_value) return;
  const std::string prefix = section + "." + what + axis;
  source.fail_at(prefix + "_max", fmt(max_value) + " must be greater than " + prefix + "_min (" +
                                      fmt(min_value) + ")");
}

struct Interval {
  double lo, hi;
  bool contains(double value) const { return value >= lo && value <= hi; }
  std::string to_string() const { return fmt(lo) + ".." + fmt(hi); }
};

void require_in_workspace(const SourceMap& source, const WorkspaceBox& box, const std::string& path,
                          const Eigen::Vector3d& p_base) {
  const Interval axes[3] = {
      {box.x_min_mm, box.x_max_mm}, {box.y_min_mm, box.y_max_mm}, {box.z_min_mm, box.z_max_mm}};
  const char* names[3] = {"x", "y", "z"};
  for (int i = 0; i < 3; ++i) {
    if (!axes[i].contains(p_base[i])) {
      source.fail_at(path, std::string(names[i]) + " = " + fmt(p_base[i]) +
                               " is outside the robot workspace (" + names[i] + " " +
                               axes[i].to_string() + ")");
    }
  }
}

void require_within_correction(const SourceMap& source, const RobotSpec& robot,
                               const std::string& path, const Eigen::Vector3d& p_base) {
  const Eigen::Vector3d start(robot.rsi_start.x_mm, robot.rsi_start.y_mm, robot.rsi_start.z_mm);
  const double distance = (p_base - start).norm();
  if (distance <= robot.max_correction_mm) return;
  const std::string where =
      path == "bin" ? "the floor corner (" + fmt(p_base.x()) + ", " + fmt(p_base.y()) + ") " : "";
  source.fail_at(path, where + "is " + fmt(std::round(distance * 10) / 10) +
                           " mm from robot.rsi_start, beyond robot.max_correction (" +
                           fmt(robot.max_correction_mm) + ")");
}

Eigen::Vector3d position(const KukaFrame& frame) {
  return {frame.x_mm, frame.y_mm, frame.z_mm};
}

void check_bin_and_tubes(const CellConfig& config, const SourceMap& source) {
  const BinSpec& bin = config.bin;
  require_increasing(source, "bin", "x", bin.x_min_mm, bin.x_max_mm);
  require_increasing(source, "bin", "y", bin.y_min_mm, bin.y_max_mm);
  if (bin.floor_removal_mm >= config.pellet.diameter_mm) {
    source.fail_at("bin.floor_removal", fmt(bin.floor_removal_mm) +
                                            " must be smaller than pellet.diameter (" +
                                            fmt(config.pellet.diameter_mm) + ")");
  }
  const TubeRackSpec& tubes = config.tubes;
  if (tubes.inner_diameter_mm <= config.pellet.diameter_mm) {
    source.fail_at("tubes.inner_diameter", fmt(tubes.inner_diameter_mm) +
                                               " must be greater than pellet.diameter (" +
                                               fmt(config.pellet.diameter_mm) + ")");
  }
  for (std::size_t j = 0; j < tubes.mouths_base_mm.size(); ++j) {
    for (std::size_t i = 0; i < j; ++i) {
      const double gap = (tubes.mouths_base_mm[j] - tubes.mouths_base_mm[i]).norm();
      if (gap < tubes.inner_diameter_mm) {
        source.fail_at("tubes.mouths[" + std::to_string(j) + "]",
                       "is " + fmt(gap) + " mm from tubes.mouths[" + std::to_string(i) +
                           "], closer than tubes.inner_diameter (" + fmt(tubes.inner_diameter_mm) +
                           ")");
      }
    }
  }
}

// A raw value the driver would skip for want of an address is a config mistake, not a default.
void check_llt(const LltSpec& llt, const SourceMap& source) {
  const struct {
    std::int64_t value;
    std::uint64_t address;
    const char* value_key;
    const char* register_key;
  } writes[] = {{llt.trigger_value, llt.registers.trigger, "trigger_value", "trigger"},
                {llt.laser_power_value, llt.registers.laser_power, "laser_power_value", "laser_power"},
                {llt.rearrangement_value, llt.registers.rearrangement, "rearrangement_value", "rearrangement"},
                {llt.heartbeat_timeout_ms > 0 ? llt.heartbeat_timeout_ms : -1, llt.registers.heartbeat_timeout,
                 "heartbeat_timeout_ms", "heartbeat_timeout"}};
  for (const auto& write : writes) {
    if (write.value >= 0 && write.address == 0) {
      source.fail_at(std::string("scanner.llt.") + write.value_key,
                     std::to_string(write.value) + " is set but scanner.llt.registers." + write.register_key +
                         " is 0 (not written): give the address or set " +
                         (write.value_key == std::string("heartbeat_timeout_ms") ? "0" : "-1"));
    }
  }
}

void check_scanner(const ScannerSpec& scanner, const SourceMap& source) {
  if (!is_ipv4_address(scanner.address)) {
    source.fail_at("scanner.address",
                   "'" + printable(scanner.address) + "' is not an IPv4 address like 127.0.0.1");
  }
  if (scanner.z_min_mm >= scanner.z_max_mm) {
    source.fail_at("scanner.z_max", fmt(scanner.z_max_mm) +
                                        " must be greater than scanner.z_min (" +
                                        fmt(scanner.z_min_mm) + ")");
  }
  if (scanner.detector_p_sensor_mm.norm() < 1.0) {
    source.fail_at("scanner.detector_p_sensor",
                   "is at the laser origin; triangulation needs a baseline of at least 1 mm");
  }
  check_llt(scanner.llt, source);
}

bool is_identifier(const std::string& text) {
  return !text.empty() && text.size() <= 64 && std::all_of(text.begin(), text.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_';
  });
}

// After the cycle check: the bounds below are fractions of a valid cycle.
void check_rsi_threads(const RobotSpec& robot, const SourceMap& source) {
  const int cycle_us = robot.cycle_ms * 1000;
  if (robot.rsi_spin_us * 2 >= cycle_us) {
    source.fail_at("robot.rsi_spin_us", std::to_string(robot.rsi_spin_us) + " must be below half the cycle (" +
                                            std::to_string(cycle_us / 2) +
                                            " us): the RSI thread spins up to twice this per cycle");
  }
  if (robot.rsi_standby_after_us >= cycle_us) {
    source.fail_at("robot.rsi_standby_after_us",
                   std::to_string(robot.rsi_standby_after_us) + " must be below the cycle (" +
                       std::to_string(cycle_us) + " us): a standby reply after it is late anyway");
  }
  if (robot.rsi_standby_reply && robot.rsi_cpu >= 0 && robot.rsi_standby_cpu == robot.rsi_cpu) {
    source.fail_at("robot.rsi_standby_cpu",
                   std::to_string(robot.rsi_standby_cpu) + " is robot.rsi_cpu too: with the standby reply on "
                   "the two threads need different CPUs, or a stop of that CPU stops both");
  }
}

void check_robot_link(const RobotSpec& robot, const SourceMap& source) {
  if (!is_ipv4_address(robot.rsi_listen_address)) {
    source.fail_at("robot.rsi_listen_address", "'" + printable(robot.rsi_listen_address) +
                                                   "' is not an IPv4 address like 127.0.0.1");
  }
  if (!is_identifier(robot.sentype)) {
    source.fail_at("robot.sentype", "'" + printable(robot.sentype) +
                                        "' must be 1 to 64 letters, digits or '_' (it goes into "
                                        "the RSI XML as an attribute)");
  }
  if (robot.cycle_ms != 4 && robot.cycle_ms != 12) {
    source.fail_at("robot.cycle_ms",
                   std::to_string(robot.cycle_ms) + " must be 4 (#IPO_FAST) or 12 (#IPO)");
  }
  if (robot.link_lost_cycles > robot.rsi_timeout_cycles) {
    source.fail_at("robot.link_lost_cycles", std::to_string(robot.link_lost_cycles) +
                                                 " must not exceed robot.rsi_timeout_cycles (" +
                                                 std::to_string(robot.rsi_timeout_cycles) +
                                                 "), or the controller gives up before we notice");
  }
  check_rsi_threads(robot, source);
}

// The names go into the XML as element names and are matched exactly by the parser: each must
// be an identifier, and no two elements of one telegram may share a name.
void check_telegram_names(const RsiTelegramSpec& t, const SourceMap& source) {
  using Named = std::pair<std::string, const std::string*>;
  const std::vector<Named> names{{"rob_root", &t.rob_root},           {"sen_root", &t.sen_root},
                                 {"actual_pose", &t.actual_pose},     {"setpoint_pose", &t.setpoint_pose},
                                 {"actual_axes", &t.actual_axes},     {"setpoint_axes", &t.setpoint_axes},
                                 {"external_axes", &t.external_axes}, {"delay", &t.delay},
                                 {"ipoc", &t.ipoc},                   {"cart_correction", &t.cart_correction},
                                 {"axis_correction", &t.axis_correction}, {"stop", &t.stop},
                                 {"message", &t.message}};
  // Built with += : gcc 12 warns (-Wrestrict, a false positive) on long operator+ chains here.
  const auto refuse = [&](const std::string& key, const std::string& name, const std::string& why) {
    std::string message = "'";
    message += printable(name);
    message += "' ";
    message += why;
    source.fail_at("robot.telegram." + key, message);
  };
  const std::string not_a_name = "must be 1 to 64 letters, digits or '_' (an XML element name)";
  for (const auto& [key, name] : names) {
    if (!name->empty() && !is_identifier(*name)) refuse(key, *name, not_a_name);
  }
  for (const auto& name : t.digital_inputs) {
    if (!is_identifier(name)) refuse("digital_inputs", name, not_a_name);
  }
  // Elements of the robot's telegram, then of ours (IPOC is in both).
  std::vector<Named> rob{names.begin() + 2, names.begin() + 9};
  for (const auto& name : t.digital_inputs) rob.emplace_back("digital_inputs", &name);
  std::vector<Named> sen{names[8], names[9], names[10], names[11], names[12]};
  for (const std::vector<Named>* telegram : {&rob, &sen}) {
    for (std::size_t i = 0; i < telegram->size(); ++i) {
      for (std::size_t j = 0; j < i; ++j) {
        const auto& [key, name] = (*telegram)[i];
        if (!name->empty() && *name == *(*telegram)[j].second) {
          refuse(key, *name, "is already the name of robot.telegram." + (*telegram)[j].first + " in the same telegram");
        }
      }
    }
  }
}

void check_robot_limits(const RobotSpec& robot, const SourceMap& source) {
  const double step_at_max_speed = robot.max_speed_mm_s * robot.cycle_ms / 1000.0;
  if (robot.max_step_mm < step_at_max_speed) {
    source.fail_at("robot.max_step", fmt(robot.max_step_mm) +
                                         " is less than one cycle at robot.max_speed_mm_s (" +
                                         fmt(step_at_max_speed) + " mm per " +
                                         std::to_string(robot.cycle_ms) + " ms cycle)");
  }
  if (robot.max_step_mm > robot.max_correction_mm) {
    source.fail_at("robot.max_step", fmt(robot.max_step_mm) +
                                         " must not exceed robot.max_correction (" +
                                         fmt(robot.max_correction_mm) + ")");
  }
  const WorkspaceBox& box = robot.workspace;
  require_increasing(source, "robot", "x", box.x_min_mm, box.x_max_mm, "workspace.");
  require_increasing(source, "robot", "y", box.y_min_mm, box.y_max_mm, "workspace.");
  require_increasing(source, "robot", "z", box.z_min_mm, box.z_max_mm, "workspace.");
}

void require_bin_in_workspace(const SourceMap& source, const BinSpec& bin,
                              const WorkspaceBox& box) {
  struct Side {
    const char* path;
    const char* axis;
    double value;
    Interval allowed;
  };
  const Interval x{box.x_min_mm, box.x_max_mm}, y{box.y_min_mm, box.y_max_mm},
      z{box.z_min_mm, box.z_max_mm};
  const Side sides[] = {{"bin.x_min", "x", bin.x_min_mm, x},
                        {"bin.x_max", "x", bin.x_max_mm, x},
                        {"bin.y_min", "y", bin.y_min_mm, y},
                        {"bin.y_max", "y", bin.y_max_mm, y},
                        {"bin.floor_z", "z", bin.floor_z_mm, z},
                        {"bin.wall_height", "z", bin.floor_z_mm + bin.wall_height_mm, z}};
  for (const Side& side : sides) {
    if (side.allowed.contains(side.value)) continue;
    const std::string what =
        std::string(side.path) == "bin.wall_height" ? "the bin top at z = " : "";
    source.fail_at(side.path, what + fmt(side.value) + " is outside the robot workspace (" +
                                  side.axis + " " + side.allowed.to_string() + ")");
  }
}

// Everything the robot must reach lies in the workspace and within the correction limit.
void check_reachability(const CellConfig& config, const SourceMap& source) {
  const RobotSpec& robot = config.robot;
  const BinSpec& bin = config.bin;
  require_in_workspace(source, robot.workspace, "robot.rsi_start", position(robot.rsi_start));
  require_in_workspace(source, robot.workspace, "robot.home", position(robot.home));
  require_within_correction(source, robot, "robot.home", position(robot.home));
  require_bin_in_workspace(source, bin, robot.workspace);
  for (double x : {bin.x_min_mm, bin.x_max_mm}) {
    for (double y : {bin.y_min_mm, bin.y_max_mm}) {
      require_within_correction(source, robot, "bin", Eigen::Vector3d(x, y, bin.floor_z_mm));
    }
  }
  for (std::size_t i = 0; i < config.tubes.mouths_base_mm.size(); ++i) {
    const std::string path = "tubes.mouths[" + std::to_string(i) + "]";
    require_in_workspace(source, robot.workspace, path, config.tubes.mouths_base_mm[i]);
    require_within_correction(source, robot, path, config.tubes.mouths_base_mm[i]);
  }
}

void require_distinct(const SourceMap& source, const std::string& section,
                      const std::vector<std::pair<std::string, int>>& addresses) {
  for (std::size_t j = 0; j < addresses.size(); ++j) {
    for (std::size_t i = 0; i < j; ++i) {
      if (addresses[i].second == addresses[j].second) {
        source.fail_at(section + "." + addresses[j].first, std::to_string(addresses[j].second) +
                                                               " is already used by " + section +
                                                               "." + addresses[i].first);
      }
    }
  }
}

void check_gripper(const CellConfig& config, const SourceMap& source) {
  const GripperIoMap& gripper = config.gripper;
  if (!is_ipv4_address(gripper.address)) {
    source.fail_at("gripper.address",
                   "'" + printable(gripper.address) + "' is not an IPv4 address like 127.0.0.1");
  }
  require_distinct(source, "gripper.coils",
                   {{"vacuum_on", gripper.coil_vacuum_on},
                    {"blow_off", gripper.coil_blow_off},
                    {"open", gripper.coil_open},
                    {"close", gripper.coil_close}});
  std::vector<std::pair<std::string, int>> inputs = {{"vacuum_ok", gripper.input_vacuum_ok},
                                                      {"part_present", gripper.input_part_present},
                                                      {"open_reached", gripper.input_open_reached},
                                                      {"closed_reached", gripper.input_closed_reached}};
  for (std::size_t t = 0; t < gripper.input_tube_mouth.size(); ++t) {
    inputs.push_back({"tube_mouth[" + std::to_string(t) + "]", gripper.input_tube_mouth[t]});
  }
  require_distinct(source, "gripper.discrete_inputs", inputs);
  const std::size_t tubes = config.tubes.mouths_base_mm.size();
  if (!gripper.input_tube_mouth.empty() && gripper.input_tube_mouth.size() != tubes) {
    source.fail_at("gripper.discrete_inputs.tube_mouth",
                   std::to_string(gripper.input_tube_mouth.size()) + " inputs for " + std::to_string(tubes) +
                       " tubes: one per tube (tubes.mouths order), or [] when not wired");
  }

  const double watchdog_counts = gripper.watchdog_time_ms / gripper.watchdog_unit_ms;
  if (gripper.watchdog_register >= 0 && watchdog_counts > kMaxModbusAddress) {
    source.fail_at("gripper.watchdog.time_ms",
                   fmt(gripper.watchdog_time_ms) + " needs " + fmt(std::ceil(watchdog_counts)) +
                       " counts of gripper.watchdog.unit_ms; a register holds at most 65535");
  }
  if (gripper.tool == "vacuum" && gripper.cup_diameter_mm >= config.pellet.diameter_mm) {
    source.fail_at("gripper.cup_diameter",
                   fmt(gripper.cup_diameter_mm) + " must be smaller than pellet.diameter (" +
                       fmt(config.pellet.diameter_mm) + ") or the cup cannot seal on a pellet");
  }
  if (gripper.tool == "vacuum" && gripper.tool_radius_mm < 0.5 * gripper.cup_diameter_mm) {
    source.fail_at("gripper.tool_radius", fmt(gripper.tool_radius_mm) + " is less than the cup radius (" +
                                              fmt(0.5 * gripper.cup_diameter_mm) + "): the body carries the cup");
  }
}

void check_camera_and_classes(const CellConfig& config, const SourceMap& source) {
  const CameraSpec& camera = config.camera;
  if (camera.cx_px >= camera.width_px) {
    source.fail_at("camera.cx_px", fmt(camera.cx_px) + " must be inside the image (width_px " +
                                       std::to_string(camera.width_px) + ")");
  }
  if (camera.cy_px >= camera.height_px) {
    source.fail_at("camera.cy_px", fmt(camera.cy_px) + " must be inside the image (height_px " +
                                       std::to_string(camera.height_px) + ")");
  }
  const ClassificationSpec& classes = config.classification;
  if (classes.standing_max_tilt_deg >= classes.lying_min_tilt_deg) {
    source.fail_at("classification.lying_min_tilt",
                   fmt(classes.lying_min_tilt_deg) +
                       " must be greater than classification.standing_max_tilt (" +
                       fmt(classes.standing_max_tilt_deg) + ")");
  }
}

}  // namespace

bool is_ipv4_address(std::string_view text) {
  int parts = 0;
  while (true) {
    std::size_t digits = 0;
    int value = 0;
    while (digits < text.size() && std::isdigit(static_cast<unsigned char>(text[digits]))) {
      value = value * 10 + (text[digits] - '0');
      if (++digits > 3) return false;
    }
    if (digits == 0 || value > 255 || (digits > 1 && text.front() == '0')) return false;
    ++parts;
    text.remove_prefix(digits);
    if (text.empty()) return parts == 4;
    if (text.front() != '.' || parts == 4) return false;
    text.remove_prefix(1);
  }
}

void check_cell_config(const CellConfig& config, const SourceMap& source) {
  check_bin_and_tubes(config, source);
  check_scanner(config.scanner, source);
  check_robot_link(config.robot, source);
  check_telegram_names(config.robot.telegram, source);
  check_robot_limits(config.robot, source);
  check_reachability(config, source);
  check_gripper(config, source);
  check_camera_and_classes(config, source);
}

}  // namespace pelletcell::config_detail
