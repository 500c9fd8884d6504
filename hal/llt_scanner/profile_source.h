#pragma once
// Where the daemon gets laser profiles from: pelletcell-sim's profile stream ("sim"), a recorded
// file ("replay") or a real scanCONTROL over GigE Vision ("llt", Aravis: llt_profile_source.h).
// A slow device: the sim source has its own thread (the replay source needs none); every method
// is thread-safe; never call one from the RSI thread.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/config/cell_config.h"
#include "core/scan/profile.h"
#include "core/scan/profile_codec.h"

namespace pelletcell::scanner {

enum class ScannerState : std::uint8_t {
  unconfigured,
  inactive,      // configured, no connection
  connecting,    // first connection attempt
  connected,     // link up, not acquiring
  acquiring,     // link up, START sent, profiles kept
  reconnecting,  // the link was lost or refused; retrying with backoff (cause in last_error)
  faulted        // cannot continue without a new configure()/activate() (cause in last_error)
};
const char* to_string(ScannerState state);

struct ScannerStatus {
  ScannerState state = ScannerState::unconfigured;
  std::uint64_t profiles = 0;    // profiles kept since configure()
  std::uint64_t lost = 0;        // sensor profile counter gaps while acquiring (24-bit wrap)
  std::uint64_t frames_bad = 0;  // frames that failed to parse (each drops the connection)
  std::string last_error;        // empty until something went wrong; stays after recovery
  // Additions beyond docs/cell-architecture.md:
  std::uint64_t dropped = 0;          // kept-buffer overflow: take_profiles() was not called
  std::uint64_t sequence_gaps = 0;    // frames the server skipped for this client (slow reader)
  std::uint64_t connects = 0;         // successful connections (1 + reconnects)
  std::size_t buffered = 0;           // profiles waiting for take_profiles()
};

struct ProfileSourceSettings {
  std::string driver = "sim";  // sim | replay | llt
  std::string address;
  std::uint16_t port = 0;
  std::string replay_path;
  double timeout_ms = 1000;  // connect timeout
  // Additions beyond docs/cell-architecture.md:
  std::size_t max_profiles = 30000;  // kept at most (60 s at 500 Hz); beyond: dropped, counted
  double reconnect_min_ms = 50;      // backoff starts here, doubles per failure ...
  double reconnect_max_ms = 2000;    // ... up to this
  ProfileScaling scaling;            // raw -> mm of the decoded profiles (not on the wire)
  // replay: false keeps the recorded host_receive_ns; true shifts them so that the first profile
  // is stamped at the monotonic time of start_acquisition() (intervals kept).
  bool replay_restamp = false;
  // llt only (from the cell description; the sim and replay sources ignore them):
  int points_per_profile = 1280;
  double profile_rate_hz = 500;
  double exposure_us = 500;
  LltSpec llt;  // scanner.llt: transfer mode, registers, buffers (llt_settings_from)
};

// driver/address/port (and the llt sensor settings) from the cell description; the rest default.
ProfileSourceSettings settings_from(const ScannerSpec& scanner);

class ProfileSource {
 public:
  virtual ~ProfileSource() = default;
  virtual void configure(const ProfileSourceSettings&) = 0;  // throws ConfigError
  virtual void activate() = 0;                                 // connects (thread)
  virtual void deactivate() = 0;
  virtual void start_acquisition() = 0;  // profiles from now on are kept (host_receive_ns stamped on receipt)
  virtual void stop_acquisition() = 0;
  virtual std::vector<Profile> take_profiles() = 0;  // everything kept since the last take
  virtual ScannerStatus status() const = 0;
};

// A configured source for settings.driver: "sim" | "replay" | "llt" (DeviceError when the build
// has no Aravis); anything else ConfigError.
std::unique_ptr<ProfileSource> make_profile_source(const ProfileSourceSettings& settings);

// Polls status() until it reports `state` (true) or `timeout_ms` passes (false).
bool wait_for_state(const ProfileSource& source, ScannerState state, double timeout_ms);

}  // namespace pelletcell::scanner
