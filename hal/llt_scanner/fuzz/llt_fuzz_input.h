#pragma once
// How fuzz_llt_buffer reads its input, shared with the corpus replay test
// (tests/llt_scanner/test_llt_corpus.cpp) so both check the same thing. Three header bytes choose
// the format, the rest is the payload:
//   byte 0: kind = b % 3 (full, partial_xz, container)
//   byte 1: points = 1 + b % 64
//   byte 2: bits 0-1 field count - 1 (1..3, container), bits 2-3 / 4-5 the first two fields'
//           kinds (0 x, 1 z, 2+ skip; a third field is skip), bit 6 timestamp, bit 7 little
//           endian; for full mode bits 6-7 are the reflection slot.
// Any bytes: a result or a ProtocolError, never a crash; a payload that decodes must satisfy the
// invariants checked below (std::abort otherwise, which libFuzzer reports).
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <span>

#include "core/common/error.h"
#include "hal/llt_scanner/llt_buffer.h"

namespace pelletcell::scanner::llt::fuzz {

struct FuzzOutcome {
  bool decoded = false;   // false: too short for the header, or ProtocolError
  std::size_t profiles = 0;
};

inline PayloadFormat format_from_header(std::uint8_t b0, std::uint8_t b1, std::uint8_t b2) {
  PayloadFormat format;
  format.kind = static_cast<PayloadKind>(b0 % 3);
  format.points = 1 + b1 % 64;
  if (format.kind == PayloadKind::full) format.reflection = (b2 >> 6) & 3;
  const auto field = [](unsigned v) {
    return v == 0 ? ContainerField::x : v == 1 ? ContainerField::z : ContainerField::skip;
  };
  format.container.fields.clear();
  const unsigned count = (b2 & 3u) % 3u + 1u;
  if (count >= 1) format.container.fields.push_back(field((b2 >> 2) & 3u));
  if (count >= 2) format.container.fields.push_back(field((b2 >> 4) & 3u));
  if (count >= 3) format.container.fields.push_back(ContainerField::skip);
  format.container.timestamp = (b2 >> 6) & 1u;
  format.container.little_endian = (b2 >> 7) & 1u;
  return format;
}

inline FuzzOutcome run_fuzz_input(std::span<const std::uint8_t> data) {
  FuzzOutcome outcome;
  if (data.size() < 3) return outcome;
  const PayloadFormat format = format_from_header(data[0], data[1], data[2]);
  const auto payload = data.subspan(3);
  try {
    const auto profiles = decode_payload(payload, format);
    if (profiles.empty() || profiles.size() * payload_unit_bytes(format) != payload.size()) std::abort();
    SequenceTracker tracker;
    for (const Profile& p : profiles) {
      if (p.x_raw.size() != format.points || p.z_raw.size() != format.points) std::abort();
      if (p.stamp.counter >= kProfileCounterModulo) std::abort();
      const ShutterTimes t = shutter_times(p.stamp);
      if (!(t.mid_s >= 0 && t.mid_s < kSensorClockWrapS && t.exposure_s >= 0)) std::abort();
      const SequenceStep step = tracker.observe(p.stamp);
      if (!std::isfinite(step.mid_unwrapped_s)) std::abort();
      if (valid_points_mm(p).size() > format.points) std::abort();
    }
    if (tracker.totals().profiles + tracker.totals().duplicates != profiles.size()) std::abort();
    outcome.decoded = true;
    outcome.profiles = profiles.size();
  } catch (const ProtocolError&) {
  }
  return outcome;
}

}  // namespace pelletcell::scanner::llt::fuzz
