// Reads every section of a cell file into CellConfig (all keys are required, see docs/config.md),
// then runs the cross-field checks. yaml-cpp stays inside core/config.
#include "core/config/config_loader.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdio>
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

// GigE Vision registers are 32-bit words at 32-bit addresses (GVCP READREG/WRITEREG).
constexpr long long kMaxRegister = 0xFFFFFFFFLL;

bool is_feature_name(const std::string& text) {
  return !text.empty() && text.size() <= 64 && !std::isdigit(static_cast<unsigned char>(text.front())) &&
         std::all_of(text.begin(), text.end(),
                     [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; });
}

LltContainerSpec read_llt_container(MapReader& llt, const SourceMap& source) {
  MapReader section = llt.map("container", {"fields", "byte_order", "profiles_per_container"});
  LltContainerSpec out;
  constexpr std::size_t kMaxFields = 64;
  out.fields = section.text_list("fields", kMaxFields);
  const std::string where = section.child_path("fields");
  bool known = true;
  for (std::size_t i = 0; i < out.fields.size(); ++i) {
    const std::string& field = out.fields[i];
    if (field != "x" && field != "z" && field != "skip") {
      known = false;
      source.report_at(where, "item " + std::to_string(i) + " '" + config_detail::printable(field) +
                                  "' is not one of: x, z, skip");
    }
  }
  const auto count = [&](const char* name) { return std::count(out.fields.begin(), out.fields.end(), name); };
  if (known && (count("z") != 1 || count("x") > 1)) {
    source.report_at(where, "needs exactly one z and at most one x (skip for any other field)");
  }
  out.little_endian = section.choice("byte_order", {"big_endian", "little_endian"}) == "little_endian";
  out.profiles_per_container = section.integer("profiles_per_container", 1, 8192);
  return out;
}

LltRegistersSpec read_llt_registers(MapReader& llt, const SourceMap& source) {
  MapReader section = llt.map(
      "registers", {"exposure", "idle", "trigger", "laser_power", "rearrangement", "heartbeat_timeout"});
  const auto address = [&](const char* key) {
    const long long value = section.integer_or_hex(key, 0, kMaxRegister);
    if (value % 4 != 0) {
      char hex[24];
      std::snprintf(hex, sizeof hex, "0x%llx", value);
      source.report_at(section.child_path(key), std::string(hex) + " is not a multiple of 4 (registers are 32-bit words)");
    }
    return static_cast<std::uint64_t>(value);
  };
  LltRegistersSpec out;
  out.exposure = address("exposure");
  out.idle = address("idle");
  out.trigger = address("trigger");
  out.laser_power = address("laser_power");
  out.rearrangement = address("rearrangement");
  out.heartbeat_timeout = address("heartbeat_timeout");
  return out;
}

LltSpec read_llt(MapReader& scanner, const SourceMap& source) {
  MapReader section = scanner.map(
      "llt", {"expected_vendor", "transfer_mode", "reflection", "transmission_feature", "transmission_value",
              "trigger_value", "laser_power_value", "rearrangement_value", "container", "packet_size",
              "heartbeat_timeout_ms", "stream_timeout_ms", "aravis_buffers", "pool_buffers", "registers"});
  LltSpec out;
  out.expected_vendor = section.text_or_empty("expected_vendor");
  out.transfer_mode = section.choice("transfer_mode", {"partial_xz", "full", "container"});
  out.reflection = section.integer("reflection", 0, 3);
  const std::size_t errors_before = source.recorded();  // no second error about a stand-in
  out.transmission_feature = section.text("transmission_feature");
  if (source.recorded() == errors_before && !is_feature_name(out.transmission_feature)) {
    // Appended in steps: GCC 12 warns falsely (-Wrestrict) on "'" + string.
    std::string message = config_detail::printable(out.transmission_feature);
    message.insert(0, 1, '\'');
    message += "' is not a GenICam feature name";
    source.report_at(section.child_path("transmission_feature"), message);
  }
  out.transmission_value = section.text_or_empty("transmission_value");
  out.trigger_value = section.integer_or_hex("trigger_value", -1, kMaxRegister);
  out.laser_power_value = section.integer_or_hex("laser_power_value", -1, kMaxRegister);
  out.rearrangement_value = section.integer_or_hex("rearrangement_value", -1, kMaxRegister);
  out.container = read_llt_container(section, source);
  out.packet_size = section.integer("packet_size", 0, 16384);
  constexpr int kMinPacket = 576;  // the smallest datagram every IPv4 host takes; less is a typo
  if (out.packet_size != 0 && out.packet_size < kMinPacket) {
    source.report_at(section.child_path("packet_size"),
                     std::to_string(out.packet_size) + " is below " + std::to_string(kMinPacket) +
                         " bytes (0 leaves the device's)");
  }
  out.heartbeat_timeout_ms = section.integer("heartbeat_timeout_ms", 0, 600000);
  out.stream_timeout_ms = section.number("stream_timeout_ms", closed(0, 3600000));
  out.aravis_buffers = section.integer("aravis_buffers", 2, 1024);
  out.pool_buffers = section.integer("pool_buffers", 2, 4096);
  out.registers = read_llt_registers(section, source);
  return out;
}

ScannerSpec read_scanner(MapReader& root, const SourceMap& source) {
  MapReader section =
      root.map("scanner", {"model", "points_per_profile", "profile_rate_hz", "exposure_us", "z_min",
                           "z_max", "fan_half_angle", "detector_p_sensor", "max_incidence",
                           "noise_sigma", "outlier_probability", "clock_drift_ppm",
                           "clock_offset_s", "T_flange_sensor", "max_mount_deviation", "driver",
                           "address", "port", "time_offset_ms", "llt"});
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
  out.llt = read_llt(section, source);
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

CellConfig parse_with(std::string_view yaml_text, SourceMap& source) {
  CellConfig config;
  try {
    config = read_cell(config_detail::parse_single_document(yaml_text, source), source);
  } catch (const YAML::Exception& error) {
    // Should not happen (the reader checks node kinds first); keep it a ConfigError regardless.
    source.fail(error.mark.is_null() ? 0 : error.mark.line + 1, "", error.msg);
  }
  // Cross-field checks on stand-ins would report what is not in the file.
  if (source.recorded() == 0) config_detail::check_cell_config(config, source);
  return config;
}

std::string read_cell_file(const std::string& path) {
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
  std::string text((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  if (file.bad()) throw ConfigError(path + ": cannot read cell config: read error");
  return text;
}

}  // namespace

CellConfig parse_cell_config(std::string_view yaml_text, const std::string& source_name) {
  SourceMap source(source_name);
  return parse_with(yaml_text, source);
}

CellConfig load_cell_config(const std::string& path) {
  return parse_cell_config(read_cell_file(path), path);
}

CellConfigCheck check_cell_config_text(std::string_view yaml_text, const std::string& source_name) {
  CellConfigCheck out;
  SourceMap source(source_name);
  source.collect_into(&out.errors);
  try {
    CellConfig config = parse_with(yaml_text, source);
    if (out.errors.empty()) out.config = std::move(config);
  } catch (const ConfigError& error) {
    out.errors.push_back(error.what());  // the document as a whole, or the first cross-field check
  }
  return out;
}

CellConfigCheck check_cell_config_file(const std::string& path) {
  std::string text;
  try {
    text = read_cell_file(path);
  } catch (const ConfigError& error) {
    CellConfigCheck out;
    out.errors.push_back(error.what());
    return out;
  }
  return check_cell_config_text(text, path);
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
