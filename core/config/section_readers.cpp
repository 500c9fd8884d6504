// The per-section readers of a cell file (section_readers.h); the scanner section is in
// scanner_section.cpp.
#include "core/config/section_readers.h"

#include <algorithm>
#include <optional>
#include <vector>

#include "core/common/error.h"

namespace pelletcell::config_detail {

KukaFrame read_frame(MapReader& parent, const std::string& key) {
  MapReader frame = parent.map(key, {"x", "y", "z", "a", "b", "c"});
  KukaFrame out;
  out.x_mm = frame.number("x", closed(-kMaxCoordinateMm, kMaxCoordinateMm));
  out.y_mm = frame.number("y", closed(-kMaxCoordinateMm, kMaxCoordinateMm));
  out.z_mm = frame.number("z", closed(-kMaxCoordinateMm, kMaxCoordinateMm));
  out.a_deg = frame.number("a", closed(-180, 180));
  out.b_deg = frame.number("b", closed(-180, 180));
  out.c_deg = frame.number("c", closed(-180, 180));
  return out;
}

Eigen::Vector3d read_point(MapReader& point) {
  const auto range = closed(-kMaxCoordinateMm, kMaxCoordinateMm);
  return {point.number("x", range), point.number("y", range), point.number("z", range)};
}

std::uint16_t read_port(MapReader& section, const std::string& key) {
  return static_cast<std::uint16_t>(section.integer(key, 1, 65535));
}

namespace {

constexpr long long kMaxModbusAddress = 65535;

// The horizontal extent of a box in base coordinates (the bin, the robot's workspace).
template <class Box>
void read_xy_extent(MapReader& section, Box& out) {
  const auto coordinate = closed(-kMaxCoordinateMm, kMaxCoordinateMm);
  out.x_min_mm = section.number("x_min", coordinate);
  out.x_max_mm = section.number("x_max", coordinate);
  out.y_min_mm = section.number("y_min", coordinate);
  out.y_max_mm = section.number("y_max", coordinate);
}

PelletSpec read_pellet(MapReader& root) {
  MapReader section = root.map("pellet", {"diameter", "length"});
  PelletSpec out;
  out.diameter_mm = section.number("diameter", positive_up_to(200));
  out.length_mm = section.number("length", positive_up_to(500));
  return out;
}

BinSpec read_bin(MapReader& root) {
  MapReader section = root.map(
      "bin", {"x_min", "x_max", "y_min", "y_max", "floor_z", "wall_height", "floor_removal"});
  const auto coordinate = closed(-kMaxCoordinateMm, kMaxCoordinateMm);
  BinSpec out;
  read_xy_extent(section, out);
  out.floor_z_mm = section.number("floor_z", coordinate);
  out.wall_height_mm = section.number("wall_height", positive_up_to(2000));
  out.floor_removal_mm = section.number("floor_removal", closed(0, 10));
  return out;
}

TubeRackSpec read_tubes(MapReader& root) {
  MapReader section = root.map("tubes", {"inner_diameter", "capacity", "mouths"});
  TubeRackSpec out;
  out.inner_diameter_mm = section.number("inner_diameter", positive_up_to(200));
  out.capacity = section.integer("capacity", 1, 100000);
  for (MapReader& mouth : section.list_of_maps("mouths", 1, 256, {"x", "y", "z"})) {
    out.mouths_base_mm.push_back(read_point(mouth));
  }
  return out;
}

WorkspaceBox read_workspace(MapReader& robot) {
  MapReader section =
      robot.map("workspace", {"x_min", "x_max", "y_min", "y_max", "z_min", "z_max"});
  const auto coordinate = closed(-kMaxCoordinateMm, kMaxCoordinateMm);
  WorkspaceBox out;
  read_xy_extent(section, out);
  out.z_min_mm = section.number("z_min", coordinate);
  out.z_max_mm = section.number("z_max", coordinate);
  return out;
}

RsiTelegramSpec read_telegram(MapReader& robot) {
  MapReader section = robot.map(
      "telegram", {"rob_root", "sen_root", "actual_pose", "setpoint_pose", "actual_axes", "setpoint_axes",
                   "external_axes", "delay", "ipoc", "cart_correction", "axis_correction", "stop", "message",
                   "digital_inputs"});
  RsiTelegramSpec out;
  out.rob_root = section.text("rob_root");
  out.sen_root = section.text("sen_root");
  out.actual_pose = section.text("actual_pose");
  out.setpoint_pose = section.text("setpoint_pose");
  out.actual_axes = section.text("actual_axes");
  out.setpoint_axes = section.text("setpoint_axes");
  out.external_axes = section.text("external_axes");
  out.delay = section.text("delay");
  out.ipoc = section.text("ipoc");
  out.cart_correction = section.text_or_empty("cart_correction");
  out.axis_correction = section.text_or_empty("axis_correction");
  out.stop = section.text_or_empty("stop");
  out.message = section.text_or_empty("message");
  out.digital_inputs = section.text_list("digital_inputs", 8);
  return out;
}

RobotSpec read_robot(MapReader& root) {
  MapReader section = root.map(
      "robot",
      {"rsi_listen_address", "rsi_port", "sentype", "cycle_ms", "link_lost_cycles",
       "rsi_timeout_cycles", "corrections", "max_speed_mm_s", "max_accel_mm_s2", "max_jerk_mm_s3",
       "max_angular_speed_deg_s", "max_angular_accel_deg_s2", "max_angular_jerk_deg_s3", "max_step",
       "max_correction", "max_correction_angle", "workspace", "home", "rsi_start", "telegram",
       "rsi_standby_reply", "rsi_cpu", "rsi_standby_cpu", "rsi_spin_us", "rsi_standby_after_us"});
  RobotSpec out;
  out.rsi_listen_address = section.text("rsi_listen_address");
  out.rsi_port = read_port(section, "rsi_port");
  out.sentype = section.text("sentype");
  out.cycle_ms = section.integer("cycle_ms", 1, 1000);
  out.link_lost_cycles = section.integer("link_lost_cycles", 1, 100000);
  out.rsi_timeout_cycles = section.integer("rsi_timeout_cycles", 1, 100000);
  out.absolute_corrections = section.choice("corrections", {"absolute", "relative"}) == "absolute";
  out.rsi_standby_reply = section.boolean("rsi_standby_reply");
  // A cpu_set_t holds CPUs 0..1023. The bounds that depend on the cycle are in config_checks.cpp.
  out.rsi_cpu = section.integer("rsi_cpu", -1, 1023);
  out.rsi_standby_cpu = section.integer("rsi_standby_cpu", -1, 1023);
  out.rsi_spin_us = section.integer("rsi_spin_us", 0, 1000000);
  out.rsi_standby_after_us = section.integer("rsi_standby_after_us", 1, 1000000);
  out.max_speed_mm_s = section.number("max_speed_mm_s", positive_up_to(10000));
  out.max_accel_mm_s2 = section.number("max_accel_mm_s2", positive_up_to(100000));
  out.max_jerk_mm_s3 = section.number("max_jerk_mm_s3", positive_up_to(10000000));
  out.max_angular_speed_deg_s = section.number("max_angular_speed_deg_s", positive_up_to(1000));
  out.max_angular_accel_deg_s2 = section.number("max_angular_accel_deg_s2", positive_up_to(100000));
  out.max_angular_jerk_deg_s3 = section.number("max_angular_jerk_deg_s3", positive_up_to(10000000));
  out.max_step_mm = section.number("max_step", positive_up_to(100));
  out.max_correction_mm = section.number("max_correction", positive_up_to(kMaxCoordinateMm));
  out.max_correction_deg = section.number("max_correction_angle", positive_up_to(180));
  out.workspace = read_workspace(section);
  out.home = read_frame(section, "home");
  out.rsi_start = read_frame(section, "rsi_start");
  out.telegram = read_telegram(section);
  return out;
}

// Modbus addresses, one per tube in tube order; [] = not wired.
std::vector<int> read_address_list(MapReader& section, const std::string& key, const SourceMap& source) {
  constexpr std::size_t kMaxItems = 256;
  const std::string where = section.child_path(key);
  std::vector<int> out;
  const std::vector<std::string> items = section.text_list(key, kMaxItems);
  for (std::size_t i = 0; i < items.size(); ++i) {
    const std::optional<long long> address = parse_integer(items[i]);
    if (!address || *address < 0 || *address > kMaxModbusAddress) {
      source.fail_at(where, "item " + std::to_string(i) + " '" + printable(items[i]) +
                                "' is not a Modbus address 0.." + std::to_string(kMaxModbusAddress));
    }
    out.push_back(static_cast<int>(*address));
  }
  return out;
}

GripperIoMap read_gripper(MapReader& root, const SourceMap& source) {
  MapReader section = root.map(
      "gripper", {"address", "port", "unit_id", "timeout_ms", "tool", "coils", "discrete_inputs",
                  "input_registers", "vacuum_ok_mbar", "cup_diameter", "cup_max_tilt", "tool_radius",
                  "tool_length", "watchdog", "T_flange_tcp"});
  GripperIoMap out;
  out.address = section.text("address");
  out.port = read_port(section, "port");
  out.unit_id = section.integer("unit_id", 0, 255);
  out.timeout_ms = section.number("timeout_ms", positive_up_to(60000));
  out.tool = section.choice("tool", {"vacuum", "two_finger"});
  MapReader coils = section.map("coils", {"vacuum_on", "blow_off", "open", "close"});
  out.coil_vacuum_on = coils.integer("vacuum_on", 0, kMaxModbusAddress);
  out.coil_blow_off = coils.integer("blow_off", 0, kMaxModbusAddress);
  out.coil_open = coils.integer("open", 0, kMaxModbusAddress);
  out.coil_close = coils.integer("close", 0, kMaxModbusAddress);
  MapReader inputs = section.map("discrete_inputs",
                                 {"vacuum_ok", "part_present", "open_reached", "closed_reached", "tube_mouth"});
  out.input_vacuum_ok = inputs.integer("vacuum_ok", 0, kMaxModbusAddress);
  out.input_part_present = inputs.integer("part_present", 0, kMaxModbusAddress);
  out.input_open_reached = inputs.integer("open_reached", 0, kMaxModbusAddress);
  out.input_closed_reached = inputs.integer("closed_reached", 0, kMaxModbusAddress);
  out.input_tube_mouth = read_address_list(inputs, "tube_mouth", source);
  MapReader registers = section.map("input_registers", {"vacuum_mbar"});
  out.register_vacuum_mbar = registers.integer("vacuum_mbar", 0, kMaxModbusAddress);
  out.vacuum_ok_mbar = section.number("vacuum_ok_mbar", positive_up_to(1013));
  out.cup_diameter_mm = section.number("cup_diameter", positive_up_to(200));
  out.cup_max_tilt_deg = section.number("cup_max_tilt", closed(0, 90));
  out.tool_radius_mm = section.number("tool_radius", positive_up_to(200));
  out.tool_length_mm = section.number("tool_length", positive_up_to(1000));
  MapReader watchdog = section.map("watchdog", {"register", "time_ms", "unit_ms"});
  out.watchdog_register = watchdog.integer("register", -1, kMaxModbusAddress);
  out.watchdog_time_ms = watchdog.number("time_ms", closed(0, 3600000));
  out.watchdog_unit_ms = watchdog.number("unit_ms", positive_up_to(60000));
  out.T_flange_tcp = read_frame(section, "T_flange_tcp");
  return out;
}

CameraSpec read_camera(MapReader& root) {
  MapReader section = root.map("camera", {"enabled", "width_px", "height_px", "fx_px", "fy_px",
                                          "cx_px", "cy_px", "T_base_camera", "driver", "address", "port",
                                          "replay_dir", "exposure_us", "frame_rate_hz", "timeout_ms"});
  CameraSpec out;
  out.enabled = section.boolean("enabled");
  out.width_px = section.integer("width_px", 1, 100000);
  out.height_px = section.integer("height_px", 1, 100000);
  out.fx_px = section.number("fx_px", positive_up_to(1e6));
  out.fy_px = section.number("fy_px", positive_up_to(1e6));
  out.cx_px = section.number("cx_px", closed(0, 100000));
  out.cy_px = section.number("cy_px", closed(0, 100000));
  out.T_base_camera = read_frame(section, "T_base_camera");
  out.driver = section.choice("driver", {"sim", "replay", "aravis"});
  out.address = section.text("address");
  out.port = read_port(section, "port");
  out.replay_dir = section.text_or_empty("replay_dir");
  out.exposure_us = section.number("exposure_us", positive_up_to(10000000));
  out.frame_rate_hz = section.number("frame_rate_hz", positive_up_to(1000));
  out.timeout_ms = section.number("timeout_ms", positive_up_to(60000));
  return out;
}

ClassificationSpec read_classification(MapReader& root) {
  MapReader section = root.map("classification", {"standing_max_tilt", "lying_min_tilt"});
  ClassificationSpec out;
  out.standing_max_tilt_deg = section.number("standing_max_tilt", closed(0, 90));
  out.lying_min_tilt_deg = section.number("lying_min_tilt", closed(0, 90));
  return out;
}

// A list of distinct sweep passes, 1 to kMaxScanPasses of them, each in [0, kMaxPass].
std::vector<int> read_scan_passes(MapReader& section, const SourceMap& source) {
  constexpr std::size_t kMaxScanPasses = 4;
  constexpr long long kMaxPass = 2;
  const std::string where = section.child_path("scan_passes");
  const std::vector<std::string> items = section.text_list("scan_passes", kMaxScanPasses);
  if (items.empty()) source.fail_at(where, "at least one pass is needed (0 straight down, 1 and 2 tilted)");
  std::vector<int> passes;
  for (std::size_t i = 0; i < items.size(); ++i) {
    const std::optional<long long> pass = parse_integer(items[i]);
    if (!pass || *pass < 0 || *pass > kMaxPass) {
      source.fail_at(where, "item " + std::to_string(i) + " '" + printable(items[i]) +
                                "' is not a pass 0.." + std::to_string(kMaxPass));
    }
    if (std::find(passes.begin(), passes.end(), static_cast<int>(*pass)) != passes.end()) {
      source.fail_at(where, "pass " + items[i] + " is listed twice");
    }
    passes.push_back(static_cast<int>(*pass));
  }
  return passes;
}

PickingPolicy read_picking(MapReader& root, const SourceMap& source) {
  MapReader section = root.map(
      "picking", {"scan_speed_mm_s", "approach_distance", "approach_speed_mm_s", "transfer_height",
                  "tube_release_height", "tube_pass_timeout_ms", "vacuum_timeout_ms", "max_attempts", "retry_shift",
                  "max_recovery_scans", "max_picks_per_scan", "scan_passes", "infer_empty",
                  "turned_after_batch", "turned_in_plan"});
  PickingPolicy out;
  out.scan_speed_mm_s = section.number("scan_speed_mm_s", positive_up_to(10000));
  out.approach_distance_mm = section.number("approach_distance", positive_up_to(1000));
  out.approach_speed_mm_s = section.number("approach_speed_mm_s", positive_up_to(10000));
  out.transfer_height_mm = section.number("transfer_height", closed(-kMaxCoordinateMm, kMaxCoordinateMm));
  out.tube_release_height_mm = section.number("tube_release_height", closed(0, 1000));
  out.tube_pass_timeout_ms = section.number("tube_pass_timeout_ms", positive_up_to(60000));
  out.vacuum_timeout_ms = section.number("vacuum_timeout_ms", positive_up_to(60000));
  out.max_attempts = section.integer("max_attempts", 1, 100);
  out.retry_shift_mm = section.number("retry_shift", closed(0, 100));
  out.max_recovery_scans = section.integer("max_recovery_scans", 0, 100);
  out.max_picks_per_scan = section.integer("max_picks_per_scan", 0, 100000);
  out.scan_passes = read_scan_passes(section, source);
  out.infer_empty = section.boolean("infer_empty");
  out.turned_after_batch = section.boolean("turned_after_batch");
  out.turned_in_plan = section.boolean("turned_in_plan");
  return out;
}

DaemonSpec read_daemon(MapReader& root) {
  MapReader section = root.map("daemon", {"state_dir", "socket", "socket_group", "log_level"});
  DaemonSpec out;
  out.state_dir = section.text("state_dir");
  out.socket_path = section.text("socket");
  out.socket_group = section.text("socket_group");
  out.log_level =
      section.choice("log_level", {"trace", "debug", "info", "warn", "error", "critical", "off"});
  return out;
}

}  // namespace

CellConfig read_cell(const YAML::Node& document, SourceMap& source) {
  const int first_line = document.Mark().is_null() ? 1 : document.Mark().line + 1;
  MapReader root(
      document, "", first_line,
      {"pellet", "bin", "tubes", "scanner", "robot", "gripper", "camera", "classification",
       "picking", "daemon"},
      source);
  CellConfig config;
  config.source_path = source.file();
  // When collecting, an error that ends one section's reading is recorded and the next section read.
  const auto section = [&](auto& field, auto read) {
    if (!source.collecting()) {
      field = read();
      return;
    }
    try {
      field = read();
    } catch (const ConfigError& error) {
      source.record(error.what());
    }
  };
  section(config.pellet, [&] { return read_pellet(root); });
  section(config.bin, [&] { return read_bin(root); });
  section(config.tubes, [&] { return read_tubes(root); });
  section(config.scanner, [&] { return read_scanner(root, source); });
  section(config.robot, [&] { return read_robot(root); });
  section(config.gripper, [&] { return read_gripper(root, source); });
  section(config.camera, [&] { return read_camera(root); });
  section(config.classification, [&] { return read_classification(root); });
  section(config.picking, [&] { return read_picking(root, source); });
  section(config.daemon, [&] { return read_daemon(root); });
  return config;
}

}  // namespace pelletcell::config_detail
