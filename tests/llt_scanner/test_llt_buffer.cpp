// The llt driver's payload decoder against buffers built here, byte by byte, from known values in
// mm and seconds: the encoder below shares no code with core/scan/profile_codec or llt_buffer,
// so a layout mistake in the decoder cannot be mirrored by the test.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <vector>

#include "core/common/error.h"
#include "hal/llt_scanner/llt_buffer.h"

using namespace pelletcell;
using namespace pelletcell::scanner::llt;

namespace {

// --- independent encoder -------------------------------------------------------------------
void put16(std::vector<std::uint8_t>& b, std::size_t at, std::uint16_t v, bool little = false) {
  b.at(at + (little ? 1 : 0)) = static_cast<std::uint8_t>(v >> 8);
  b.at(at + (little ? 0 : 1)) = static_cast<std::uint8_t>(v & 0xFF);
}
void put32(std::vector<std::uint8_t>& b, std::size_t at, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) b.at(at + i) = static_cast<std::uint8_t>(v >> (24 - 8 * i));
}
// 29xx-100: x = (raw - 32768) * 0.005, z = (raw - 32768) * 0.005 + 250, so raw = mm / 0.005 + 32768.
std::uint16_t raw_x(double x_mm) { return static_cast<std::uint16_t>(std::lround(x_mm / 0.005) + 32768); }
std::uint16_t raw_z(double z_mm) { return static_cast<std::uint16_t>(std::lround((z_mm - 250.0) / 0.005) + 32768); }
// Sensor clock word: 7 bits seconds, 13 bits cycles of 1/8000 s, 12 bits offset of 1/3072 cycle.
std::uint32_t clock_word(std::uint32_t s, std::uint32_t cycle, std::uint32_t offset) {
  return (s << 25) | (cycle << 12) | offset;
}
struct Stamp {
  std::uint32_t counter, open, din, close;
};
void put_stamp(std::vector<std::uint8_t>& b, std::size_t end, const Stamp& s) {
  put32(b, end - 16, s.counter);
  put32(b, end - 12, s.open);
  put32(b, end - 8, s.din);
  put32(b, end - 4, s.close);
}

struct Point {
  double x_mm, z_mm;
  bool valid;
};

std::vector<Point> known_points(std::size_t n) {
  std::vector<Point> pts;
  for (std::size_t i = 0; i < n; ++i) {
    // Across the line, -40 .. +40 mm, heights around 250 mm; every third point has no reflection.
    pts.push_back({-40.0 + 80.0 * static_cast<double>(i) / static_cast<double>(n - 1),
                   250.0 + 12.345 * std::sin(0.3 * static_cast<double>(i)), i % 3 != 1});
  }
  return pts;
}

const Stamp kStamp{0x123456, clock_word(5, 4000, 1536), 0xA5A5A5A5, clock_word(5, 4004, 0)};
// 5 + 4000/8000 + 1536/(8000*3072) and 5 + 4004/8000.
constexpr double kOpenS = 5.5000625, kCloseS = 5.5005;

}  // namespace

TEST_CASE("partial x/z payload: mm values, no-point, the stamp, the last 4 points lost", "[llt][decode]") {
  const std::size_t n = 12;
  const auto pts = known_points(n);
  std::vector<std::uint8_t> buf(n * 4, 0);
  for (std::size_t i = 0; i < n; ++i) {
    if (!pts[i].valid) continue;  // raw z = 0: no reflection
    put16(buf, i * 4, raw_x(pts[i].x_mm));
    put16(buf, i * 4 + 2, raw_z(pts[i].z_mm));
  }
  put_stamp(buf, buf.size(), kStamp);
  PayloadFormat format;
  format.kind = PayloadKind::partial_xz;
  format.points = n;
  const auto profiles = decode_payload(buf, format);
  REQUIRE(profiles.size() == 1);
  const Profile& p = profiles[0];
  REQUIRE(p.size() == n);
  for (std::size_t i = 0; i < n; ++i) {
    INFO(i);
    const bool expect_valid = pts[i].valid && i < n - 4;
    CHECK(p.valid(i) == expect_valid);
    if (!expect_valid) continue;
    CHECK(p.scaling.x_mm(p.x_raw[i]) == Approx(pts[i].x_mm).margin(0.0025));
    CHECK(p.scaling.z_mm(p.z_raw[i]) == Approx(pts[i].z_mm).margin(0.0025));
  }
  const auto mm = valid_points_mm(p);
  std::size_t expected_valid = 0;
  for (std::size_t i = 0; i < n - 4; ++i) expected_valid += pts[i].valid;
  REQUIRE(mm.size() == expected_valid);
  CHECK(mm[0].x_mm == Approx(-40.0).margin(1e-9));
  CHECK(mm[0].z_mm == Approx(250.0).margin(1e-9));
  CHECK(p.stamp.counter == 0x123456);
  CHECK(p.stamp.encoder_or_din == 0xA5A5A5A5);
  const ShutterTimes t = shutter_times(p.stamp);
  CHECK(t.open_s == Approx(kOpenS).epsilon(1e-12));
  CHECK(t.close_s == Approx(kCloseS).epsilon(1e-12));
  CHECK(t.exposure_s == Approx(0.0004375).epsilon(1e-9));
  CHECK(t.mid_s == Approx((kOpenS + kCloseS) / 2).epsilon(1e-12));
}

TEST_CASE("full payload: 64 bytes per point, reflection slot chosen, big-endian fields", "[llt][decode]") {
  const std::size_t n = 5;
  const auto pts = known_points(n);
  for (std::size_t reflection : {0u, 2u}) {
    INFO("reflection " << reflection);
    std::vector<std::uint8_t> buf(n * 64, 0);
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t r = 0; r < 4; ++r) {
        const std::size_t at = i * 64 + r * 16;
        // Other slots hold a different, plausible second reflection: must not leak through.
        const bool wanted = r == reflection;
        if (wanted && !pts[i].valid) continue;
        const std::uint32_t packed = (12u << 20) | (700u << 10) | 128u;  // width, max intensity, threshold
        put32(buf, at, packed);
        put16(buf, at + 4, raw_x(wanted ? pts[i].x_mm : 1.0));
        put16(buf, at + 6, raw_z(wanted ? pts[i].z_mm : 300.0));
        put32(buf, at + 8, 123456);  // moment 0
        put32(buf, at + 12, 654321);  // moment 1
      }
    }
    put_stamp(buf, buf.size(), kStamp);  // over reflection 3 of the last point
    PayloadFormat format;
    format.kind = PayloadKind::full;
    format.points = n;
    format.reflection = reflection;
    const auto profiles = decode_payload(buf, format);
    REQUIRE(profiles.size() == 1);
    const Profile& p = profiles[0];
    for (std::size_t i = 0; i < n; ++i) {
      INFO(i);
      REQUIRE(p.valid(i) == pts[i].valid);
      if (!pts[i].valid) continue;
      CHECK(p.scaling.x_mm(p.x_raw[i]) == Approx(pts[i].x_mm).margin(0.0025));
      CHECK(p.scaling.z_mm(p.z_raw[i]) == Approx(pts[i].z_mm).margin(0.0025));
    }
    CHECK(p.stamp.counter == 0x123456);
    CHECK(shutter_times(p.stamp).open_s == Approx(kOpenS).epsilon(1e-12));
  }
}

TEST_CASE("container payload: rows of fields then the stamp, both byte orders", "[llt][decode]") {
  const std::size_t n = 6, rows = 3;
  const auto pts = known_points(n);
  for (bool little : {false, true}) {
    INFO("little endian " << little);
    ContainerLayout layout;
    layout.fields = {ContainerField::z, ContainerField::skip, ContainerField::x};
    layout.timestamp = true;
    layout.little_endian = little;
    const std::size_t row_bytes = 3 * n * 2 + 16;
    std::vector<std::uint8_t> buf(rows * row_bytes, 0);
    for (std::size_t r = 0; r < rows; ++r) {
      const std::size_t base = r * row_bytes;
      for (std::size_t i = 0; i < n; ++i) {
        const double dz = static_cast<double>(r);  // each row 1 mm higher
        put16(buf, base + i * 2, pts[i].valid ? raw_z(pts[i].z_mm + dz) : 0, little);
        put16(buf, base + (n + i) * 2, 0xBEEF, little);  // intensity: skipped
        put16(buf, base + (2 * n + i) * 2, raw_x(pts[i].x_mm), little);
      }
      put_stamp(buf, base + row_bytes, {static_cast<std::uint32_t>(100 + r), clock_word(1, static_cast<std::uint32_t>(16 * r), 0), 0,
                                         clock_word(1, static_cast<std::uint32_t>(16 * r + 4), 0)});
    }
    PayloadFormat format;
    format.kind = PayloadKind::container;
    format.points = n;
    format.container = layout;
    REQUIRE(payload_unit_bytes(format) == row_bytes);
    const auto profiles = decode_payload(buf, format);
    REQUIRE(profiles.size() == rows);
    for (std::size_t r = 0; r < rows; ++r) {
      const Profile& p = profiles[r];
      CHECK(p.stamp.counter == 100 + r);
      // Row r opens at 1 + 16r/8000 s and closes 4 cycles (0.5 ms) later.
      CHECK(shutter_times(p.stamp).mid_s == Approx(1.0 + (16.0 * r + 2.0) / 8000.0).epsilon(1e-12));
      for (std::size_t i = 0; i < n; ++i) {
        INFO("row " << r << " point " << i);
        REQUIRE(p.valid(i) == pts[i].valid);  // no point lost under the stamp in container rows
        if (!pts[i].valid) continue;
        CHECK(p.scaling.x_mm(p.x_raw[i]) == Approx(pts[i].x_mm).margin(0.0025));
        CHECK(p.scaling.z_mm(p.z_raw[i]) == Approx(pts[i].z_mm + r).margin(0.0025));
      }
    }
  }
}

TEST_CASE("payload sizes that do not fit are clear errors", "[llt][decode]") {
  PayloadFormat format;
  format.points = 8;
  format.kind = PayloadKind::partial_xz;
  std::vector<std::uint8_t> buf(31, 0);
  CHECK_THROWS_WITH(decode_payload(buf, format), Catch::Contains("must be 32 bytes, got 31"));
  format.kind = PayloadKind::full;
  CHECK_THROWS_WITH(decode_payload(buf, format), Catch::Contains("must be 512 bytes"));
  format.reflection = 4;
  buf.assign(512, 0);
  CHECK_THROWS_AS(decode_payload(buf, format), ProtocolError);
  format.kind = PayloadKind::container;
  format.container.fields = {ContainerField::x, ContainerField::z};
  buf.assign(2 * (8 * 4 + 16) + 10, 0);
  CHECK_THROWS_WITH(decode_payload(buf, format), Catch::Contains("not a whole number") && Catch::Contains("48 bytes rows"));
  buf.clear();
  CHECK_THROWS_AS(decode_payload(buf, format), ProtocolError);
  format.container.fields = {ContainerField::x, ContainerField::skip};
  CHECK_THROWS_WITH(container_row_bytes(format.container, 8), Catch::Contains("exactly one z"));
  format.container.fields = {};
  CHECK_THROWS_AS(container_row_bytes(format.container, 8), ProtocolError);
  format.points = 0;
  CHECK_THROWS_AS(payload_unit_bytes(format), ProtocolError);
}

TEST_CASE("shutter times across the 128 s wrap", "[llt][time]") {
  // Opens 0.5 ms before the wrap (127 s + 7996 cycles), closes 0.25 ms after it (2 cycles).
  ProfileTimestamp stamp;
  stamp.shutter_open = clock_word(127, 7996, 0);
  stamp.shutter_close = clock_word(0, 2, 0);
  const ShutterTimes t = shutter_times(stamp);
  CHECK(t.exposure_s == Approx(0.00075).epsilon(1e-9));
  CHECK(t.mid_s == Approx(127.999875).epsilon(1e-12));  // still before the wrap
  stamp.shutter_open = clock_word(127, 7999, 0);  // opens 0.125 ms before: mid lies after it
  const ShutterTimes u = shutter_times(stamp);
  CHECK(u.mid_s == Approx(0.0000625).margin(1e-12));
  // Cycle field 8191 (> 7999, never sent by a sane sensor): 127 s + 8191/8000 s is 0.02375 s past
  // the wrap; the times stay in [0, 128) instead of escaping the wrap arithmetic.
  stamp.shutter_open = clock_word(127, 8191, 0);
  stamp.shutter_close = stamp.shutter_open;
  const ShutterTimes bad = shutter_times(stamp);
  CHECK(bad.open_s == Approx(0.023875).margin(1e-9));
  CHECK(bad.exposure_s == 0);
}

TEST_CASE("sequence tracker: gaps, duplicates, counter wrap, clock wrap, restart", "[llt][sequence]") {
  SequenceTracker tracker;
  auto stamp = [](std::uint32_t counter, double t_s) {
    // t in whole cycles: word built by hand as above.
    const auto cycles = static_cast<std::uint32_t>(std::lround(t_s * 8000));
    ProfileTimestamp s;
    s.counter = counter;
    s.shutter_open = clock_word(cycles / 8000, cycles % 8000, 0);
    s.shutter_close = s.shutter_open;
    return s;
  };
  CHECK(tracker.observe(stamp(10, 1.0)).missing == 0);
  CHECK(tracker.observe(stamp(11, 1.002)).missing == 0);
  const SequenceStep gap = tracker.observe(stamp(14, 1.008));
  CHECK(gap.missing == 2);
  CHECK(tracker.observe(stamp(14, 1.008)).duplicate);
  tracker.observe(stamp(16777215, 127.998));  // a jump forward of ~16.7 M: more than half, a restart
  CHECK(tracker.totals().counter_restarts == 1);
  const SequenceStep wrap = tracker.observe(stamp(0, 0.002));  // counter and clock both wrap
  CHECK(wrap.missing == 0);
  CHECK(wrap.counter_wrapped);
  CHECK(wrap.clock_wrapped);
  CHECK(wrap.mid_unwrapped_s == Approx(128.002).epsilon(1e-12));
  const SequenceStep after = tracker.observe(stamp(3, 0.008));
  CHECK(after.missing == 2);
  CHECK_FALSE(after.clock_wrapped);
  CHECK(after.mid_unwrapped_s == Approx(128.008).epsilon(1e-12));
  const SequenceTotals& totals = tracker.totals();
  CHECK(totals.lost == 4);
  CHECK(totals.gaps == 2);
  CHECK(totals.duplicates == 1);
  CHECK(totals.counter_wraps == 1);
  CHECK(totals.clock_wraps == 1);
  CHECK(totals.profiles == 6);  // 7 seen, one duplicate
  tracker.reset();  // a new acquisition: the pause is not loss
  CHECK(tracker.observe(stamp(500, 3.0)).missing == 0);
  CHECK(tracker.totals().lost == 4);
}
