#pragma once
// The "llt" profile source: a real scanCONTROL over GigE Vision, through Aravis (the library the
// vendor's Linux SDK is itself built on). No Aravis or glib here: the driver is one translation
// unit (llt_aravis_profile_source.cpp); without Aravis in the build make_llt_profile_source
// throws DeviceError. Facts, what is verified and what a real sensor still needs:
// docs/llt-driver.md.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "core/config/cell_config.h"
#include "hal/llt_scanner/llt_buffer.h"
#include "hal/llt_scanner/profile_source.h"

namespace pelletcell::scanner {

// Register addresses written with arv_device_write_register; 0 = not written. The sensor
// registers take values in 10 us steps (exposure, idle).
struct LltRegisters {
  std::uint64_t exposure = 0xf0f0081c;
  std::uint64_t idle = 0xf0f00800;
  std::uint64_t trigger = 0xf0f00830;
  std::uint64_t laser_power = 0xf0f00824;
  std::uint64_t rearrangement = 0;  // container layout register: address not in our reference
  std::uint64_t heartbeat_timeout = 0x938;  // GigE Vision bootstrap register (ms)
};

struct LltSettings {
  // Refuse a device whose GenICam vendor name does not contain this (case-insensitive; "" = any).
  // The vendor string a real scanCONTROL reports is unverified here (docs/llt-driver.md).
  std::string expected_vendor = "MICRO-EPSILON";
  llt::PayloadFormat format;              // transfer mode, points per profile, container layout
  std::size_t profiles_per_container = 32;  // container mode: image height (rows)
  double exposure_us = 500;               // > 0; written in 10 us steps
  double idle_us = 1500;                  // >= 0; profile rate = 1 / (exposure + idle)
  // Raw register values the reference does not give (unverified): written only when set.
  std::optional<std::uint32_t> trigger_value;
  std::optional<std::uint32_t> laser_power_value;
  std::optional<std::uint32_t> rearrangement_value;
  // GenICam features. The transfer-mode feature is named in the reference, its values are not:
  // written (as a string) only when transmission_value is set (unverified).
  std::string transmission_feature = "TransmissionType";
  std::string transmission_value;
  // Container mode writes PixelFormat = Mono16, Width = row bytes / 2 and Height =
  // profiles_per_container (the reference: "many profiles in one Mono16 image").
  std::uint32_t packet_size = 0;          // GevSCPSPacketSize in bytes; 0 = leave the device's
  std::uint32_t heartbeat_timeout_ms = 0;  // 0 = leave the device's (Aravis keeps it alive)
  LltRegisters registers;
  std::size_t aravis_buffers = 8;   // buffers handed to Aravis's stream (each payload-sized)
  std::size_t pool_buffers = 32;    // our pool: filled by the transport callback, decoded in order
  // Acquiring with no buffer for this long counts as a silent sensor: reconnect. 0 = off (an
  // external trigger may legitimately pause).
  double stream_timeout_ms = 0;
};

// The LLT part of a cell description: points, exposure, idle from profile_rate_hz (ConfigError
// when exposure does not fit in one period) and everything of scanner.llt (transfer mode, container
// layout, raw values, registers, buffers, timeouts); then check_llt_settings. ConfigError names
// the key for a value the loader would not have let through.
LltSettings llt_settings_from(const ScannerSpec& scanner);
LltSettings llt_settings_from(const ProfileSourceSettings& settings);

// ConfigError for settings the driver cannot use (make_llt_profile_source calls it).
void check_llt_settings(const LltSettings& llt);
// Microseconds -> register value in 10 us steps; ConfigError if it does not fit 32 bits.
std::uint32_t llt_register_steps(double us, const char* what);

// Statistics beyond ScannerStatus (which carries profiles, lost, frames_bad, dropped, connects).
struct LltStatistics {
  std::uint64_t buffers = 0;             // complete GVSP buffers copied into the pool
  std::uint64_t buffers_incomplete = 0;  // Aravis buffers not SUCCESS (missing packets, timeout...)
  std::uint64_t pool_overruns = 0;       // a buffer arrived with the pool full: not copied
  std::uint64_t payloads_bad = 0;        // copied but did not decode (size/layout mismatch)
  std::uint64_t control_lost = 0;        // Aravis "control-lost" (heartbeat unanswered)
  std::uint64_t stream_timeouts = 0;     // stream_timeout_ms passed without a buffer
  llt::SequenceTotals sequence;          // counter gaps, duplicates, counter and clock wraps
  std::size_t payload_bytes = 0;         // the device's payload size at the last connect
  std::string device;                    // vendor, model, serial at the last connect
};

class LltProfileSource : public ProfileSource {
 public:
  virtual LltStatistics statistics() const = 0;
};

// A source not yet configured: configure(ProfileSourceSettings) takes the address (device id,
// or IPv4 address), timeout, buffering, backoff and scaling from there.
std::unique_ptr<LltProfileSource> make_llt_profile_source(const LltSettings& llt);

// True when this build has the Aravis driver.
bool llt_driver_available();

}  // namespace pelletcell::scanner
