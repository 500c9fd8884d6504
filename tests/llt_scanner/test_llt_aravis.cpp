// The llt source through the real transport: Aravis's fake GigE Vision camera on loopback
// (tests/support/fake_gige_camera.h: real GVCP control and GVSP streaming over UDP). It streams a
// test image, not profiles, so the driver runs in container mode with a layout that fits the
// image (Mono16 rows of 64 x, 64 z, 8 stamp pixels): every decoded value is then checked against
// the fake's pattern computed independently, which tests discovery/connect, register and feature
// writes, the stream into the pool, order and the copy. Profile decoding itself is covered
// against known values in test_llt_buffer.cpp.
#include <catch2/catch.hpp>

#include <chrono>
#include <thread>

#include "core/common/error.h"
#include "hal/llt_scanner/llt_profile_source.h"
#include "tests/support/fake_gige_camera.h"

namespace pelletcell::scanner {
namespace {

using Catch::Matchers::Contains;
using test::fake_camera_mono16;
using test::FakeGigECamera;

// The fake serves on an interface address: 127.0.0.1 (lo) is the only one that is loopback.
// 127.0.0.2 is not an interface address, the fake cannot bind it; so these tests queue with the
// camera suite's fake through the fixture's per-address lock.
const char* const kFakeAddress = "127.0.0.1";
constexpr std::size_t kPoints = 64, kRows = 8;
constexpr std::uint32_t kWidthPx = (2 * kPoints * 2 + 16) / 2;  // 136
constexpr double kFakeExposureUs = 10000;  // the fake's default: pattern scale 1

// Free words of the fake's register memory stand in for the scanCONTROL registers, so the writes
// can be read back.
constexpr std::uint64_t kExposureReg = 0x8000, kIdleReg = 0x8004, kTriggerReg = 0x8008;

LltSettings fake_llt() {
  LltSettings llt;
  llt.expected_vendor = "Aravis";  // the fake's vendor name
  llt.format.kind = llt::PayloadKind::container;
  llt.format.points = kPoints;
  llt.format.container.fields = {llt::ContainerField::x, llt::ContainerField::z};
  llt.format.container.timestamp = true;
  llt.format.container.little_endian = true;  // the fake's Mono16 pixels are little-endian
  llt.profiles_per_container = kRows;
  llt.exposure_us = 500;
  llt.idle_us = 1500;
  llt.trigger_value = 7;
  llt.registers = {};
  llt.registers.exposure = kExposureReg;
  llt.registers.idle = kIdleReg;
  llt.registers.trigger = kTriggerReg;
  llt.registers.laser_power = 0;
  llt.registers.heartbeat_timeout = 0;
  llt.packet_size = 1000;
  return llt;
}

ProfileSourceSettings source_settings(const std::string& address) {
  ProfileSourceSettings s;
  s.driver = "llt";
  s.address = address;
  s.timeout_ms = 2000;
  s.reconnect_min_ms = 50;
  s.reconnect_max_ms = 400;
  return s;
}

std::uint32_t fake_register(const FakeGigECamera& fake, std::uint32_t address) {
  std::uint32_t value = 0;
  REQUIRE(arv_fake_camera_read_register(fake.registers(), address, &value));
  return value;
}

void set_frame_period_us(const FakeGigECamera& fake, std::uint32_t period_us) {
  REQUIRE(arv_fake_camera_write_register(fake.registers(), ARV_FAKE_CAMERA_REGISTER_ACQUISITION_FRAME_PERIOD_US,
                                         period_us));
}

template <class Pred>
bool wait_until(Pred pred, double timeout_ms) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::microseconds(static_cast<long>(timeout_ms * 1000));
  while (!pred()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// The frame id whose pattern starts with `first` at pixel (0, 0): 256 f mod 65535 = first, and
// 256 * 256 = 65536 = 1 (mod 65535), so f = 256 first (mod 65535).
std::uint64_t frame_of(std::uint16_t first) { return (256ull * first) % 65535ull; }

// The stamp words are big-endian over the little-endian Mono16 pixels 128.. of row `row`.
std::uint32_t pattern_word(std::uint32_t pixel, std::uint32_t row, std::uint64_t frame) {
  const std::uint16_t a = fake_camera_mono16(pixel, row, frame, kFakeExposureUs);
  const std::uint16_t b = fake_camera_mono16(pixel + 1, row, frame, kFakeExposureUs);
  return (static_cast<std::uint32_t>(a & 0xFF) << 24) | (static_cast<std::uint32_t>(a >> 8) << 16) |
         (static_cast<std::uint32_t>(b & 0xFF) << 8) | static_cast<std::uint32_t>(b >> 8);
}

// Every value of every profile against the pattern; frames strictly in order. Returns mismatches.
std::size_t pattern_mismatches(const std::vector<Profile>& profiles, std::int64_t t0_ns, std::int64_t t1_ns) {
  std::size_t bad = 0;
  std::uint64_t previous_frame = 0;
  for (std::size_t c = 0; c + kRows <= profiles.size(); c += kRows) {
    const std::uint64_t frame = frame_of(profiles[c].x_raw[0]);
    if (c > 0 && frame <= previous_frame) ++bad;
    previous_frame = frame;
    for (std::uint32_t r = 0; r < kRows; ++r) {
      const Profile& p = profiles[c + r];
      for (std::uint32_t i = 0; i < kPoints; ++i) {
        bad += p.x_raw[i] != fake_camera_mono16(i, r, frame, kFakeExposureUs);
        bad += p.z_raw[i] != fake_camera_mono16(static_cast<std::uint32_t>(kPoints) + i, r, frame, kFakeExposureUs);
      }
      const std::uint32_t stamp_px = 2 * kPoints;
      bad += p.stamp.counter != (pattern_word(stamp_px, r, frame) & 0xFFFFFFu);
      bad += p.stamp.shutter_open != pattern_word(stamp_px + 2, r, frame);
      bad += p.stamp.encoder_or_din != pattern_word(stamp_px + 4, r, frame);
      bad += p.stamp.shutter_close != pattern_word(stamp_px + 6, r, frame);
    }
    // The last row of a container is stamped with the buffer's receive time.
    const std::int64_t t = profiles[c + kRows - 1].host_receive_ns;
    bad += t < t0_ns || t > t1_ns;
  }
  return bad;
}

}  // namespace

TEST_CASE("llt over Aravis: connect by address, configure, stream the fake's image into profiles",
          "[llt][aravis][integration]") {
  FakeGigECamera fake({kFakeAddress, "LLTTEST1", ""});
  set_frame_period_us(fake, 10000);  // 100 containers/s
  auto source = make_llt_profile_source(fake_llt());
  source->configure(source_settings(kFakeAddress));
  source->activate();
  REQUIRE(wait_for_state(*source, ScannerState::connected, 15000));
  CHECK(fake_register(fake, kExposureReg) == 50);   // 500 us in 10 us steps
  CHECK(fake_register(fake, kIdleReg) == 150);      // 1500 us
  CHECK(fake_register(fake, kTriggerReg) == 7);
  CHECK(fake_register(fake, ARV_FAKE_CAMERA_REGISTER_WIDTH) == kWidthPx);
  CHECK(fake_register(fake, ARV_FAKE_CAMERA_REGISTER_HEIGHT) == kRows);
  CHECK(fake_register(fake, ARV_FAKE_CAMERA_REGISTER_PIXEL_FORMAT) == ARV_PIXEL_FORMAT_MONO_16);
  // GigE Vision bootstrap SCPS0 (stream channel 0 packet size): low 16 bits, GevSCPSPacketSize.
  CHECK((fake_register(fake, 0x0d04) & 0xFFFFu) == 1000);
  const LltStatistics at_connect = source->statistics();
  CHECK(at_connect.payload_bytes == kWidthPx * 2 * kRows);
  CHECK_THAT(at_connect.device, Contains("LLTTEST1"));

  const std::int64_t t0 = now_ns();
  source->start_acquisition();
  REQUIRE(wait_until([&] { return source->status().profiles >= 40 * kRows; }, 20000));
  source->stop_acquisition();
  REQUIRE(wait_for_state(*source, ScannerState::connected, 5000));
  const std::int64_t t1 = now_ns();
  const auto profiles = source->take_profiles();
  const ScannerStatus status = source->status();
  const LltStatistics stats = source->statistics();
  CAPTURE(stats.buffers, stats.buffers_incomplete, stats.pool_overruns, stats.payloads_bad);
  REQUIRE(profiles.size() >= 40 * kRows);
  // Whole containers only, every row decoded (the pattern's counters differ row to row: no
  // duplicates are dropped).
  CHECK(profiles.size() % kRows == 0);
  CHECK(profiles.size() == status.profiles);
  CHECK(stats.payloads_bad == 0);
  CHECK(status.frames_bad == 0);
  CHECK(pattern_mismatches(profiles, t0, t1) == 0);
  CHECK(stats.buffers >= profiles.size() / kRows);
  source->deactivate();
  CHECK(source->status().state == ScannerState::inactive);
}

TEST_CASE("llt over Aravis: no device at the address is a clear error and retried", "[llt][aravis][integration]") {
  auto source = make_llt_profile_source(fake_llt());
  source->configure(source_settings("127.0.0.3"));  // loopback, nothing answers GVCP there
  source->activate();
  REQUIRE(wait_for_state(*source, ScannerState::reconnecting, 20000));
  CHECK_THAT(source->status().last_error, Contains("no GigE Vision device answered as '127.0.0.3'"));
  CHECK(source->status().connects == 0);
  const auto t = std::chrono::steady_clock::now();
  source->deactivate();
  CHECK(std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count() < 10.0);
  CHECK(source->status().state == ScannerState::inactive);
}

TEST_CASE("llt over Aravis: a GigE device that is not a scanCONTROL is refused by name", "[llt][aravis][integration]") {
  FakeGigECamera fake({kFakeAddress, "LLTTEST2", ""});
  LltSettings llt = fake_llt();
  const LltSettings defaults;
  llt.expected_vendor = defaults.expected_vendor;  // Micro-Epsilon only
  auto source = make_llt_profile_source(llt);
  source->configure(source_settings(kFakeAddress));
  source->activate();
  REQUIRE(wait_for_state(*source, ScannerState::reconnecting, 15000));
  CHECK_THAT(source->status().last_error, Contains("LLTTEST2") && Contains("not a scanCONTROL") &&
                                              Contains("expected vendor 'MICRO-EPSILON'"));
  CHECK(source->status().connects == 0);
  // Nothing was written to it: the exposure stand-in register still holds the fake's zero.
  CHECK(fake_register(fake, kExposureReg) == 0);
  source->deactivate();
}

TEST_CASE("llt over Aravis: the sensor goes away (control lost), comes back, acquisition resumes",
          "[llt][aravis][integration]") {
  FakeGigECamera fake({kFakeAddress, "LLTTEST3", ""});
  set_frame_period_us(fake, 10000);
  auto source = make_llt_profile_source(fake_llt());
  source->configure(source_settings(kFakeAddress));
  source->activate();
  source->start_acquisition();
  REQUIRE(wait_for_state(*source, ScannerState::acquiring, 15000));
  REQUIRE(wait_until([&] { return source->status().profiles >= 5 * kRows; }, 10000));
  fake.stop();
  const auto before_loss = source->take_profiles();  // the new fake counts its frames from 0 again
  CHECK(pattern_mismatches(before_loss, 0, now_ns()) == 0);
  REQUIRE(wait_for_state(*source, ScannerState::reconnecting, 30000));
  CHECK_THAT(source->status().last_error, Contains("control channel lost"));
  CHECK(source->statistics().control_lost == 1);
  const std::uint64_t before = source->status().profiles;
  fake.start();
  set_frame_period_us(fake, 10000);
  REQUIRE(wait_for_state(*source, ScannerState::acquiring, 30000));  // the acquisition wish survives
  REQUIRE(wait_until([&] { return source->status().profiles >= before + 5 * kRows; }, 10000));
  CHECK(source->status().connects == 2);
  auto after = source->take_profiles();
  // Rows of the last container before the loss may have been decoded after the take above: start
  // where the new fake's frame count begins again.
  for (std::size_t c = after.size() / kRows * kRows; c >= 2 * kRows; c -= kRows) {
    if (frame_of(after[c - kRows].x_raw[0]) < frame_of(after[c - 2 * kRows].x_raw[0])) {
      after.erase(after.begin(), after.begin() + static_cast<std::ptrdiff_t>(c - kRows));
      break;
    }
  }
  CHECK(after.size() >= 5 * kRows);
  CHECK(pattern_mismatches(after, 0, now_ns()) == 0);
  source->deactivate();
}

TEST_CASE("llt over Aravis: buffers that do not fit the transfer format are counted, the link stays",
          "[llt][aravis][integration]") {
  FakeGigECamera fake({kFakeAddress, "LLTTEST5", ""});
  set_frame_period_us(fake, 10000);
  LltSettings llt = fake_llt();
  llt.format = {};  // partial x/z, 1280 points: 5120 bytes; the fake sends its 512 x 512 Mono8 image
  llt.packet_size = 0;
  auto source = make_llt_profile_source(llt);
  source->configure(source_settings(kFakeAddress));
  source->activate();
  source->start_acquisition();
  REQUIRE(wait_for_state(*source, ScannerState::acquiring, 15000));
  REQUIRE(wait_until([&] { return source->status().frames_bad >= 5; }, 10000));
  CHECK(source->status().state == ScannerState::acquiring);  // a GVSP buffer carries its own framing
  source->stop_acquisition();
  REQUIRE(wait_for_state(*source, ScannerState::connected, 5000));
  const ScannerStatus status = source->status();
  CHECK(status.connects == 1);
  CHECK(status.profiles == 0);
  CHECK_THAT(status.last_error, Contains("must be 5120 bytes, got 262144") && Contains("do not match the sensor"));
  CHECK(source->statistics().payloads_bad == status.frames_bad);
  CHECK(source->statistics().payload_bytes == 512 * 512);
  source->deactivate();
}

TEST_CASE("llt over Aravis: no buffer within stream_timeout_ms while acquiring -> reconnect",
          "[llt][aravis][integration]") {
  FakeGigECamera fake({kFakeAddress, "LLTTEST4", ""});
  set_frame_period_us(fake, 3000000);  // one container every 3 s
  LltSettings llt = fake_llt();
  llt.stream_timeout_ms = 300;
  auto source = make_llt_profile_source(llt);
  source->configure(source_settings(kFakeAddress));
  source->activate();
  source->start_acquisition();
  REQUIRE(wait_for_state(*source, ScannerState::acquiring, 15000));
  REQUIRE(wait_for_state(*source, ScannerState::reconnecting, 5000));
  CHECK_THAT(source->status().last_error, Contains("no profile buffer for 300 ms while acquiring"));
  CHECK(source->statistics().stream_timeouts >= 1);
  source->deactivate();
}

}  // namespace pelletcell::scanner
