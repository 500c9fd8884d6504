// Reads every section of a cell file into CellConfig (all keys are required, see docs/config.md),
// then runs the cross-field checks. yaml-cpp stays inside core/config.
#include "core/config/config_loader.h"

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "core/common/error.h"
#include "core/config/config_checks.h"
#include "core/config/yaml_document.h"
#include "core/config/yaml_map_reader.h"

namespace pelletcell {
namespace {

using config_detail::closed;
using config_detail::MapReader;
using config_detail::positive_up_to;
using config_detail::SourceMap;

constexpr double kMaxCoordinateMm = 10000;  // anything further is a typo, not a cell
constexpr long long kMaxModbusAddress = 65535;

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
  out.x_min_mm = section.number("x_min", coordinate);
  out.x_max_mm = section.number("x_max", coordinate);
  out.y_min_mm = section.number("y_min", coordinate);
  out.y_max_mm = section.number("y_max", coordinate);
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

ScannerSpec read_scanner(MapReader& root) {
  MapReader section =
      root.map("scanner", {"model", "points_per_profile", "profile_rate_hz", "exposure_us", "z_min",
                           "z_max", "fan_half_angle", "detector_p_sensor", "max_incidence",
                           "noise_sigma", "outlier_probability", "clock_drift_ppm",
                           "clock_offset_s", "T_flange_sensor", "max_mount_deviation", "driver",
                           "address", "port", "time_offset_ms"});
  ScannerSpec out;
  out.model = section.text("model");
  out.points_per_profile = section.integer("points_per_profile", 2, 8192);
  out.profile_rate_hz = section.number("profile_rate_hz", positive_up_to(100000));
  out.exposure_us = section.number("exposure_us", positive_up_to(1000000));
  out.z_min_mm = section.number("z_min", positive_up_to(5000));
  out.z_max_mm = section.number("z_max", positive_up_to(5000));
  out.fan_half_angle_deg = section.number("fan_half_angle", {0, 80, true, true});
  MapReader detector = section.map("detector_p_sensor", {"x", "y", "z"});
  out.detector_p_sensor_mm = read_point(detector);
  out.max_incidence_deg = section.number("max_incidence", positive_up_to(90));
  out.noise_sigma_mm = section.number("noise_sigma", closed(0, 10));
  out.outlier_probability = section.number("outlier_probability", closed(0, 1));
  out.clock_drift_ppm = section.number("clock_drift_ppm", closed(-10000, 10000));
  out.clock_offset_s = section.number("clock_offset_s", closed(-1e9, 1e9));
  out.T_flange_sensor = read_frame(section, "T_flange_sensor");
  out.max_mount_deviation = section.number("max_mount_deviation", positive_up_to(0.5));
  out.driver = section.choice("driver", {"sim", "replay", "llt"});
  out.address = section.text("address");
  out.port = read_port(section, "port");
  out.time_offset_ms = section.number("time_offset_ms", closed(-1000, 1000));
  return out;
}

WorkspaceBox read_workspace(MapReader& robot) {
  MapReader section =
      robot.map("workspace", {"x_min", "x_max", "y_min", "y_max", "z_min", "z_max"});
  const auto coordinate = closed(-kMaxCoordinateMm, kMaxCoordinateMm);
  WorkspaceBox out;
  out.x_min_mm = section.number("x_min", coordinate);
  out.x_max_mm = section.number("x_max", coordinate);
  out.y_min_mm = section.number("y_min", coordinate);
  out.y_max_mm = section.number("y_max", coordinate);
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
       "rsi_standby_reply"});
  RobotSpec out;
  out.rsi_listen_address = section.text("rsi_listen_address");
  out.rsi_port = read_port(section, "rsi_port");
  out.sentype = section.text("sentype");
  out.cycle_ms = section.integer("cycle_ms", 1, 1000);
  out.link_lost_cycles = section.integer("link_lost_cycles", 1, 100000);
  out.rsi_timeout_cycles = section.integer("rsi_timeout_cycles", 1, 100000);
  out.absolute_corrections = section.choice("corrections", {"absolute", "relative"}) == "absolute";
  out.rsi_standby_reply = section.boolean("rsi_standby_reply");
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
    const std::optional<long long> address = config_detail::parse_integer(items[i]);
    if (!address || *address < 0 || *address > kMaxModbusAddress) {
      source.fail_at(where, "item " + std::to_string(i) + " '" + config_detail::printable(items[i]) +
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
    const std::optional<long long> pass = config_detail::parse_integer(items[i]);
    if (!pass || *pass < 0 || *pass > kMaxPass) {
      source.fail_at(where, "item " + std::to_string(i) + " '" + config_detail::printable(items[i]) +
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
                  "turned_after_batch"});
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

CellConfig read_cell(const YAML::Node& document, SourceMap& source) {
  const int first_line = document.Mark().is_null() ? 1 : document.Mark().line + 1;
  MapReader root(
      document, "", first_line,
      {"pellet", "bin", "tubes", "scanner", "robot", "gripper", "camera", "classification",
       "picking", "daemon"},
      source);
  CellConfig config;
  config.source_path = source.file();
  config.pellet = read_pellet(root);
  config.bin = read_bin(root);
  config.tubes = read_tubes(root);
  config.scanner = read_scanner(root);
  config.robot = read_robot(root);
  config.gripper = read_gripper(root, source);
  config.camera = read_camera(root);
  config.classification = read_classification(root);
  config.picking = read_picking(root, source);
  config.daemon = read_daemon(root);
  return config;
}

}  // namespace

CellConfig parse_cell_config(std::string_view yaml_text, const std::string& source_name) {
  SourceMap source(source_name);
  CellConfig config;
  try {
    config = read_cell(config_detail::parse_single_document(yaml_text, source), source);
  } catch (const YAML::Exception& error) {
    // Should not happen (the reader checks node kinds first); keep it a ConfigError regardless.
    source.fail(error.mark.is_null() ? 0 : error.mark.line + 1, "", error.msg);
  }
  config_detail::check_cell_config(config, source);
  return config;
}

CellConfig load_cell_config(const std::string& path) {
  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error)) {
    const bool exists = std::filesystem::exists(path, error);
    throw ConfigError(
        path + ": cannot read cell config: " + (exists ? "not a regular file" : "no such file"));
  }
  // A cell file is a few kB; anything this large is the wrong file, not a cell.
  constexpr std::uintmax_t kMaxFileBytes = 1 << 20;
  if (const auto bytes = std::filesystem::file_size(path, error); !error && bytes > kMaxFileBytes) {
    throw ConfigError(path + ": cannot read cell config: " + std::to_string(bytes) +
                      " bytes is larger than the 1 MiB a cell file may have");
  }
  std::ifstream file(path, std::ios::binary);
  if (!file.is_open()) {
    throw ConfigError(path + ": cannot read cell config: " + std::strerror(errno));
  }
  const std::string text((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  if (file.bad()) throw ConfigError(path + ": cannot read cell config: read error");
  return parse_cell_config(text, path);
}

std::string default_config_path() {
  if (const char* from_environment = std::getenv("PELLETCELL_CONFIG");
      from_environment != nullptr && *from_environment != '\0') {
    return from_environment;
  }
  const std::string in_tree = std::string(PELLETCELL_CONFIG_SOURCE_DIR) + "/config/sim-cell.yaml";
  std::error_code error;
  if (std::filesystem::is_regular_file(in_tree, error)) return in_tree;
  return "/etc/pelletcell/sim-cell.yaml";
}

}  // namespace pelletcell
