// The scanner section of a cell file with its scanCONTROL keys (scanner.llt): container layout,
// GigE Vision register addresses and the GenICam names the driver sets (section_readers.h).
#include <algorithm>
#include <cctype>
#include <cstdio>
#include <string>

#include "core/config/section_readers.h"

namespace pelletcell::config_detail {
namespace {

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
      source.report_at(where, "item " + std::to_string(i) + " '" + printable(field) +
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
    std::string message = printable(out.transmission_feature);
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

}  // namespace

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

}  // namespace pelletcell::config_detail
