// LltSettings from the cell description: built with or without Aravis (the factory needs it).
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

}  // namespace

LltSettings llt_settings_from(const ScannerSpec& scanner) {
  return from_values(scanner.points_per_profile, scanner.profile_rate_hz, scanner.exposure_us);
}

LltSettings llt_settings_from(const ProfileSourceSettings& settings) {
  return from_values(settings.points_per_profile, settings.profile_rate_hz, settings.exposure_us);
}

}  // namespace pelletcell::scanner
