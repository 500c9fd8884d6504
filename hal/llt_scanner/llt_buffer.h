#pragma once
// What a scanCONTROL sends over GigE Vision (one GVSP buffer) -> our Profile. Pure functions and
// one small state machine, no Aravis, no I/O: the llt driver's consumer thread calls them, the
// tests feed them buffers built by an independent encoder, and fuzz_llt_buffer feeds them bytes.
//
// Three payload kinds (docs/llt-driver.md):
//  - profile, full: one profile, 64 bytes per point (core/scan/profile_codec.h);
//  - profile, partial x/z: one profile, 4 bytes per point;
//  - container: many profiles in one Mono16 image, one profile per row, each row the selected
//    fields (points u16 values each) and, with the timestamp flag, the 16-byte timestamp block.
//    Field order and byte order are configurable: the reference does not state them (unverified).
// The last 16 bytes of every profile (or container row) are the timestamp block: 24-bit counter,
// shutter open, encoder/digital inputs, shutter close (big-endian words).
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "core/scan/profile.h"
#include "core/scan/profile_codec.h"
#include "core/scan/sensor_clock.h"

namespace pelletcell::scanner::llt {

enum class PayloadKind : std::uint8_t { full, partial_xz, container };
const char* to_string(PayloadKind kind);

// One u16 column group of a container row. `skip` stands for any field we do not keep
// (intensity, width, moments...): it is stepped over, so the row offsets stay right.
enum class ContainerField : std::uint8_t { x, z, skip };

struct ContainerLayout {
  std::vector<ContainerField> fields{ContainerField::x, ContainerField::z};  // unverified order
  bool timestamp = true;       // the "include timestamp" rearrangement bit: 16 bytes per row
  bool little_endian = false;  // the fields' byte order (SDK "LSB" bit); the stamp stays big-endian
};

struct PayloadFormat {
  PayloadKind kind = PayloadKind::partial_xz;
  std::size_t points = 1280;       // points per profile
  std::size_t reflection = 0;      // full mode: which of the 4 reflection slots
  ContainerLayout container;       // container mode only
};

// Bytes of one container row (one profile); ProtocolError if the layout is empty, keeps no z,
// or has no points.
std::size_t container_row_bytes(const ContainerLayout& layout, std::size_t points);

// Bytes a profile-mode payload must have; for container mode: one row (a payload holds N rows).
std::size_t payload_unit_bytes(const PayloadFormat& format);

// Decodes one GVSP buffer payload into profiles, in sensor order. Profile modes: the payload must
// be exactly one profile; container: a whole number (>= 1) of rows. Anything else is a
// ProtocolError naming the expected and actual sizes. A container without the timestamp flag
// yields profiles with a zero stamp (counter 0): the driver refuses that format, since without
// counters and shutter times neither loss nor time can be known.
std::vector<Profile> decode_payload(std::span<const std::uint8_t> payload, const PayloadFormat& format,
                                    const ProfileScaling& scaling = {});

// Same, one container row (exposed for tests and the fuzz target).
Profile decode_container_row(std::span<const std::uint8_t> row, const ContainerLayout& layout,
                             std::size_t points, const ProfileScaling& scaling = {});

struct PointMm {
  double x_mm = 0;
  double z_mm = 0;
};
// The valid points of a profile in sensor mm (raw z == 0: no point, skipped), in point order.
std::vector<PointMm> valid_points_mm(const Profile& profile);

// The timestamp block decoded into seconds on the sensor clock (each value in [0, 128)).
struct ShutterTimes {
  double open_s = 0;
  double close_s = 0;
  double exposure_s = 0;  // close - open, taken modulo the 128 s wrap
  double mid_s = 0;       // open + exposure / 2, modulo 128 s
};
ShutterTimes shutter_times(const ProfileTimestamp& stamp);

// What one profile told the tracker.
struct SequenceStep {
  std::uint32_t missing = 0;   // profiles lost right before this one (counter gap)
  bool duplicate = false;      // same counter as the previous profile: the driver drops it
  bool counter_restart = false;  // counter jumped back by more than half its range: a sensor restart
  bool counter_wrapped = false;  // 16777215 -> 0 (not a gap)
  bool clock_wrapped = false;  // the shutter clock passed its 128 s wrap since the previous profile
  double mid_unwrapped_s = 0;  // shutter mid-time, unwrapped (monotonic across 128 s wraps)
};

struct SequenceTotals {
  std::uint64_t profiles = 0;
  std::uint64_t lost = 0;           // sum of `missing`
  std::uint64_t gaps = 0;           // steps with missing > 0
  std::uint64_t duplicates = 0;
  std::uint64_t counter_restarts = 0;
  std::uint64_t counter_wraps = 0;
  std::uint64_t clock_wraps = 0;
};

// Follows the counter and the shutter clock of profiles in arrival order. reset() starts a new
// baseline (a new connection or acquisition: a pause is not loss); the totals are kept.
class SequenceTracker {
 public:
  SequenceStep observe(const ProfileTimestamp& stamp);
  void reset();
  const SequenceTotals& totals() const { return totals_; }

 private:
  bool have_previous_ = false;
  std::uint32_t previous_counter_ = 0;
  SensorClockUnwrapper unwrapper_;
  SequenceTotals totals_;
};

}  // namespace pelletcell::scanner::llt
