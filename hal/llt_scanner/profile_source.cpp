#include "hal/llt_scanner/profile_source.h"

#include <chrono>
#include <thread>

#include "core/common/error.h"
#include "hal/llt_scanner/llt_profile_source.h"
#include "hal/llt_scanner/profile_source_drivers.h"

namespace pelletcell::scanner {

const char* to_string(ScannerState state) {
  switch (state) {
    case ScannerState::unconfigured: return "unconfigured";
    case ScannerState::inactive: return "inactive";
    case ScannerState::connecting: return "connecting";
    case ScannerState::connected: return "connected";
    case ScannerState::acquiring: return "acquiring";
    case ScannerState::reconnecting: return "reconnecting";
    case ScannerState::faulted: return "faulted";
  }
  return "unknown";
}

ProfileSourceSettings settings_from(const ScannerSpec& scanner) {
  ProfileSourceSettings settings;
  settings.driver = scanner.driver;
  settings.address = scanner.address;
  settings.port = scanner.port;
  settings.points_per_profile = scanner.points_per_profile;
  settings.profile_rate_hz = scanner.profile_rate_hz;
  settings.exposure_us = scanner.exposure_us;
  settings.llt = scanner.llt;
  return settings;
}

std::unique_ptr<ProfileSource> make_profile_source(const ProfileSourceSettings& settings) {
  std::unique_ptr<ProfileSource> source;
  if (settings.driver == "sim") {
    source = make_sim_profile_source();
  } else if (settings.driver == "replay") {
    source = make_replay_profile_source();
  } else if (settings.driver == "llt") {
    source = make_llt_profile_source(llt_settings_from(settings));
  } else {
    throw ConfigError("scanner.driver '" + settings.driver + "' is not one of: sim, replay, llt");
  }
  source->configure(settings);
  return source;
}

bool wait_for_state(const ProfileSource& source, ScannerState state, double timeout_ms) {
  const auto deadline = std::chrono::steady_clock::now() +
                        std::chrono::microseconds(static_cast<std::int64_t>(timeout_ms * 1000));
  while (source.status().state != state) {
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return true;
}

}  // namespace pelletcell::scanner
