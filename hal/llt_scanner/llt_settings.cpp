// LltSettings from the cell description and their checks: no Aravis, built with or without it.
#include <cmath>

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
  return from_values(scanner.points_per_profile, scanner.profile_rate_hz, scanner.exposure_us);
}

LltSettings llt_settings_from(const ProfileSourceSettings& settings) {
  return from_values(settings.points_per_profile, settings.profile_rate_hz, settings.exposure_us);
}

}  // namespace pelletcell::scanner
