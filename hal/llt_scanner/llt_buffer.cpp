#include "hal/llt_scanner/llt_buffer.h"

#include <algorithm>
#include <cmath>

#include "core/common/error.h"

namespace pelletcell::scanner::llt {

namespace {

constexpr std::size_t kContainerFieldBytes = 2;  // Mono16

std::uint16_t read_u16(std::span<const std::uint8_t> b, std::size_t at, bool little_endian) {
  return little_endian ? static_cast<std::uint16_t>(b[at] | (b[at + 1] << 8))
                       : static_cast<std::uint16_t>((b[at] << 8) | b[at + 1]);
}

std::string size_text(std::size_t n) { return std::to_string(n) + " bytes"; }

void check_points(std::size_t points) {
  if (points == 0) throw ProtocolError("llt payload: 0 points per profile");
}

}  // namespace

const char* to_string(PayloadKind kind) {
  switch (kind) {
    case PayloadKind::full: return "full";
    case PayloadKind::partial_xz: return "partial_xz";
    case PayloadKind::container: return "container";
  }
  return "unknown";
}

std::size_t container_row_bytes(const ContainerLayout& layout, std::size_t points) {
  check_points(points);
  if (layout.fields.empty()) throw ProtocolError("llt container: the layout has no fields");
  std::size_t z_fields = 0, x_fields = 0;
  for (const ContainerField field : layout.fields) {
    z_fields += field == ContainerField::z;
    x_fields += field == ContainerField::x;
  }
  if (z_fields != 1 || x_fields > 1)
    throw ProtocolError("llt container: the layout must hold exactly one z field and at most one x field");
  return layout.fields.size() * points * kContainerFieldBytes + (layout.timestamp ? kTimestampBlockBytes : 0);
}

std::size_t payload_unit_bytes(const PayloadFormat& format) {
  switch (format.kind) {
    case PayloadKind::full: return profile_buffer_size(ProfileTransferMode::full, format.points);
    case PayloadKind::partial_xz: return profile_buffer_size(ProfileTransferMode::partial_xz, format.points);
    case PayloadKind::container: return container_row_bytes(format.container, format.points);
  }
  throw ProtocolError("llt payload: unknown payload kind");
}

Profile decode_container_row(std::span<const std::uint8_t> row, const ContainerLayout& layout,
                             std::size_t points, const ProfileScaling& scaling) {
  const std::size_t expected = container_row_bytes(layout, points);
  if (row.size() != expected)
    throw ProtocolError("llt container: a row of " + std::to_string(points) + " points must be " +
                        size_text(expected) + ", got " + size_text(row.size()));
  Profile profile;
  profile.scaling = scaling;
  profile.x_raw.assign(points, 0);
  profile.z_raw.assign(points, Profile::kNoReflection);
  std::size_t at = 0;
  for (const ContainerField field : layout.fields) {
    std::vector<std::uint16_t>* target = field == ContainerField::x   ? &profile.x_raw
                                         : field == ContainerField::z ? &profile.z_raw
                                                                      : nullptr;
    if (target != nullptr) {
      for (std::size_t i = 0; i < points; ++i) (*target)[i] = read_u16(row, at + i * kContainerFieldBytes, layout.little_endian);
    }
    at += points * kContainerFieldBytes;
  }
  // Unlike the profile modes the stamp has its own bytes here: no point is lost under it.
  if (layout.timestamp) profile.stamp = decode_timestamp_block(row);
  return profile;
}

std::vector<Profile> decode_payload(std::span<const std::uint8_t> payload, const PayloadFormat& format,
                                    const ProfileScaling& scaling) {
  const std::size_t unit = payload_unit_bytes(format);
  std::vector<Profile> out;
  if (format.kind != PayloadKind::container) {
    if (payload.size() != unit)
      throw ProtocolError(std::string("llt payload: a ") + to_string(format.kind) + " profile of " +
                          std::to_string(format.points) + " points must be " + size_text(unit) +
                          ", got " + size_text(payload.size()));
    const auto mode = format.kind == PayloadKind::full ? ProfileTransferMode::full : ProfileTransferMode::partial_xz;
    out.push_back(decode_profile(payload, mode, format.points, scaling, format.reflection));
    return out;
  }
  if (payload.empty() || payload.size() % unit != 0)
    throw ProtocolError("llt container: " + size_text(payload.size()) + " is not a whole number (>= 1) of " +
                        size_text(unit) + " rows (" + std::to_string(format.points) + " points, " +
                        std::to_string(format.container.fields.size()) + " fields" +
                        (format.container.timestamp ? ", timestamp" : "") + ")");
  const std::size_t rows = payload.size() / unit;
  out.reserve(rows);
  for (std::size_t r = 0; r < rows; ++r) {
    out.push_back(decode_container_row(payload.subspan(r * unit, unit), format.container, format.points, scaling));
  }
  return out;
}

std::vector<PointMm> valid_points_mm(const Profile& profile) {
  std::vector<PointMm> out;
  const std::size_t n = std::min(profile.x_raw.size(), profile.z_raw.size());
  out.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (profile.z_raw[i] == Profile::kNoReflection) continue;
    out.push_back({profile.scaling.x_mm(profile.x_raw[i]), profile.scaling.z_mm(profile.z_raw[i])});
  }
  return out;
}

// The 13-bit cycle field can hold 8000..8191, which a sane sensor never sends but which would
// decode past 128 s (found by fuzz_llt_buffer): reduce, so every time stays in [0, 128).
double wrap_sensor_s(double t) {
  t = std::fmod(t, kSensorClockWrapS);
  return t < 0 ? t + kSensorClockWrapS : t;
}

ShutterTimes shutter_times(const ProfileTimestamp& stamp) {
  ShutterTimes t;
  t.open_s = wrap_sensor_s(decode_sensor_time_s(stamp.shutter_open));
  t.close_s = wrap_sensor_s(decode_sensor_time_s(stamp.shutter_close));
  t.exposure_s = wrap_sensor_s(t.close_s - t.open_s);  // an exposure straddling the wrap
  t.mid_s = wrap_sensor_s(t.open_s + t.exposure_s / 2);
  return t;
}

SequenceStep SequenceTracker::observe(const ProfileTimestamp& stamp) {
  SequenceStep step;
  const std::uint32_t counter = stamp.counter & (kProfileCounterModulo - 1);
  const double mid_s = shutter_times(stamp).mid_s;
  if (have_previous_) {
    const std::uint32_t delta = counter_delta(previous_counter_, counter);
    if (delta == 0) {
      step.duplicate = true;
      ++totals_.duplicates;
    } else if (delta > kProfileCounterModulo / 2) {
      // Far more than a gap could be: the sensor restarted (its clock too), start over.
      step.counter_restart = true;
      ++totals_.counter_restarts;
      unwrapper_.reset();
    } else {
      step.missing = delta - 1;
      step.counter_wrapped = counter < previous_counter_;
      totals_.lost += step.missing;
      totals_.gaps += step.missing > 0;
      totals_.counter_wraps += step.counter_wrapped;
    }
  }
  const int wraps_before = unwrapper_.wraps();
  step.mid_unwrapped_s = unwrapper_.unwrap(mid_s);
  step.clock_wrapped = unwrapper_.wraps() != wraps_before;
  totals_.clock_wraps += step.clock_wrapped;
  if (!step.duplicate) ++totals_.profiles;
  have_previous_ = true;
  previous_counter_ = counter;
  return step;
}

void SequenceTracker::reset() {
  have_previous_ = false;
  unwrapper_.reset();
}

}  // namespace pelletcell::scanner::llt
