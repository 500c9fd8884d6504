// LltSettings from the cell description and their checks: no Aravis, built with or without it.
#include <cmath>
#include <string>

#include "core/common/error.h"
#include "hal/llt_scanner/llt_profile_source.h"

namespace pelletcell::scanner {

namespace {

LltSettings from_values(int points, double rate_hz, double exposure_us) {
  if (points <= 0) throw ConfigError("scanner llt: points_per_profile must be > 0");
  if (!(rate_hz > 0)) throw ConfigError("scanner llt: profile_rate_hz must be > 0");
  if (!(exposure_us > 0)) throw ConfigError("scanner llt: exposure_us must be > 0");
  const double period_us = 1e6 / rate_hz;
  if (exposure_us > period_us)
    throw ConfigError("scanner llt: exposure_us " + std::to_string(exposure_us) + " does not fit in one profile period (" +
                      std::to_string(period_us) + " us at " + std::to_string(rate_hz) + " Hz)");
  LltSettings llt;
  llt.format.kind = llt::PayloadKind::partial_xz;
  llt.format.points = static_cast<std::size_t>(points);
  llt.exposure_us = exposure_us;
  llt.idle_us = period_us - exposure_us;  // profile rate = 1 / (exposure + idle)
  return llt;
}

[[noreturn]] void refuse(const std::string& key, const std::string& message) {
  throw ConfigError("scanner.llt." + key + ": " + message);
}

llt::PayloadKind payload_kind(const std::string& mode) {
  if (mode == "partial_xz") return llt::PayloadKind::partial_xz;
  if (mode == "full") return llt::PayloadKind::full;
  if (mode == "container") return llt::PayloadKind::container;
  refuse("transfer_mode", "'" + mode + "' is not one of: partial_xz, full, container");
}

llt::ContainerField container_field(const std::string& name) {
  if (name == "x") return llt::ContainerField::x;
  if (name == "z") return llt::ContainerField::z;
  if (name == "skip") return llt::ContainerField::skip;
  refuse("container.fields", "'" + name + "' is not one of: x, z, skip");
}

// -1: not written; else a 32-bit register value.
std::optional<std::uint32_t> raw_value(std::int64_t value, const char* key) {
  if (value == -1) return std::nullopt;
  if (value < 0 || value > 0xFFFFFFFFLL) refuse(key, std::to_string(value) + " is neither -1 (not written) nor a 32-bit value");
  return static_cast<std::uint32_t>(value);
}

std::uint32_t non_negative(int value, const char* key) {
  if (value < 0) refuse(key, std::to_string(value) + " must be >= 0");
  return static_cast<std::uint32_t>(value);
}

std::size_t count(int value, const char* key) {
  if (value < 0) refuse(key, std::to_string(value) + " must be >= 0");
  return static_cast<std::size_t>(value);
}

LltSettings apply(LltSettings llt, const LltSpec& spec) {
  llt.expected_vendor = spec.expected_vendor;
  llt.format.kind = payload_kind(spec.transfer_mode);
  if (spec.reflection < 0) refuse("reflection", std::to_string(spec.reflection) + " must be 0..3");
  llt.format.reflection = static_cast<std::size_t>(spec.reflection);
  llt.format.container.fields.clear();
  for (const std::string& field : spec.container.fields) llt.format.container.fields.push_back(container_field(field));
  llt.format.container.timestamp = true;  // counters and shutter times: the driver refuses a container without
  llt.format.container.little_endian = spec.container.little_endian;
  llt.profiles_per_container = count(spec.container.profiles_per_container, "container.profiles_per_container");
  llt.trigger_value = raw_value(spec.trigger_value, "trigger_value");
  llt.laser_power_value = raw_value(spec.laser_power_value, "laser_power_value");
  llt.rearrangement_value = raw_value(spec.rearrangement_value, "rearrangement_value");
  llt.transmission_feature = spec.transmission_feature;
  llt.transmission_value = spec.transmission_value;
  llt.packet_size = non_negative(spec.packet_size, "packet_size");
  llt.heartbeat_timeout_ms = non_negative(spec.heartbeat_timeout_ms, "heartbeat_timeout_ms");
  llt.registers.exposure = spec.registers.exposure;
  llt.registers.idle = spec.registers.idle;
  llt.registers.trigger = spec.registers.trigger;
  llt.registers.laser_power = spec.registers.laser_power;
  llt.registers.rearrangement = spec.registers.rearrangement;
  llt.registers.heartbeat_timeout = spec.registers.heartbeat_timeout;
  llt.aravis_buffers = count(spec.aravis_buffers, "aravis_buffers");
  llt.pool_buffers = count(spec.pool_buffers, "pool_buffers");
  llt.stream_timeout_ms = spec.stream_timeout_ms;
  check_llt_settings(llt);
  return llt;
}

constexpr double kRegisterStepUs = 10.0;  // exposure and idle registers count 10 us steps

}  // namespace

std::uint32_t llt_register_steps(double us, const char* what) {
  const double steps = std::round(us / kRegisterStepUs);
  if (!(steps >= 0) || steps > 4294967295.0)
    throw ConfigError(std::string("scanner llt: ") + what + " " + std::to_string(us) + " us does not fit the register");
  return static_cast<std::uint32_t>(steps);
}

void check_llt_settings(const LltSettings& llt) {
  try {
    llt::payload_unit_bytes(llt.format);
  } catch (const ProtocolError& e) {
    throw ConfigError(std::string("scanner llt: bad transfer format: ") + e.what());
  }
  if (llt.format.kind == llt::PayloadKind::container) {
    // Without counters and shutter times neither loss nor the profile time can be known.
    if (!llt.format.container.timestamp)
      throw ConfigError("scanner llt: container mode needs the timestamp flag (counter and shutter times per profile)");
    if (llt.profiles_per_container == 0) throw ConfigError("scanner llt: profiles_per_container must be >= 1");
    if (llt::container_row_bytes(llt.format.container, llt.format.points) % 2 != 0)
      throw ConfigError("scanner llt: container row is not a whole number of Mono16 pixels");
  }
  if (llt.format.reflection >= kReflectionsPerPoint) throw ConfigError("scanner llt: reflection must be 0..3");
  if (!(llt.exposure_us > 0)) throw ConfigError("scanner llt: exposure_us must be > 0");
  if (!(llt.idle_us >= 0)) throw ConfigError("scanner llt: idle_us must be >= 0");
  llt_register_steps(llt.exposure_us, "exposure");
  llt_register_steps(llt.idle_us, "idle");
  if (llt.aravis_buffers < 2) throw ConfigError("scanner llt: aravis_buffers must be >= 2");
  if (llt.pool_buffers < 2) throw ConfigError("scanner llt: pool_buffers must be >= 2");
  if (!(llt.stream_timeout_ms >= 0)) throw ConfigError("scanner llt: stream_timeout_ms must be >= 0");
}

LltSettings llt_settings_from(const ScannerSpec& scanner) {
  return apply(from_values(scanner.points_per_profile, scanner.profile_rate_hz, scanner.exposure_us), scanner.llt);
}

LltSettings llt_settings_from(const ProfileSourceSettings& settings) {
  return apply(from_values(settings.points_per_profile, settings.profile_rate_hz, settings.exposure_us), settings.llt);
}

}  // namespace pelletcell::scanner
