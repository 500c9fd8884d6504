// The aravis camera source against Aravis's fake GigE Vision camera on loopback (real GVCP and
// GVSP over 127.0.0.1, tests/support/fake_gige_camera.h): pixels checked against the fake's test
// pattern computed here from its definition, Mono16 fallback, timeouts, a camera that goes and
// comes back, bad addresses, incomplete frames, deactivate from another thread.
#include <catch2/catch.hpp>

#include <chrono>
#include <fstream>
#include <future>
#include <string>
#include <thread>

#include "core/common/error.h"
#include "hal/camera/camera_source.h"
#include "tests/camera/temp_dir.h"
#include "tests/support/fake_gige_camera.h"

namespace pelletcell::camera {
namespace {

using Catch::Matchers::Contains;
using test::fake_camera_mono16;
using test::fake_camera_mono8;
using test::FakeGigECamera;

CameraSourceSettings aravis_settings(const std::string& address, double exposure_us = 2000) {
  CameraSourceSettings s;
  s.driver = "aravis";
  s.address = address;
  s.timeout_ms = 2000;
  s.exposure_us = exposure_us;
  return s;
}

std::uint32_t fake_register(const FakeGigECamera& fake, std::uint32_t address) {
  std::uint32_t value = 0;
  REQUIRE(arv_fake_camera_read_register(fake.registers(), address, &value));
  return value;
}

// Every pixel, not a sample: a wrong stride or byte order shows in some row.
std::size_t mono8_mismatches(const CameraFrame& frame, double exposure_us) {
  std::size_t bad = 0;
  for (int v = 0; v < frame.height; ++v)
    for (int u = 0; u < frame.width; ++u)
      if (frame.at(u, v) != fake_camera_mono8(static_cast<std::uint32_t>(u), static_cast<std::uint32_t>(v),
                                              frame.counter, exposure_us))
        ++bad;
  return bad;
}

double elapsed_ms(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - since).count();
}

TEST_CASE("aravis source: frames from the fake GigE camera are its test pattern, Mono8 at the set exposure",
          "[camera][aravis][integration]") {
  FakeGigECamera fake;
  for (const double exposure_us : {10000.0, 2000.0}) {  // scale 1, then 1 + log10(0.2) ~ 0.301
    CAPTURE(exposure_us);
    auto source = make_camera_source(aravis_settings("127.0.0.1", exposure_us));
    CHECK(source->status().state == CameraState::inactive);
    source->activate();
    REQUIRE(source->status().state == CameraState::connected);
    CHECK(source->status().connects == 1);
    // What the driver wrote into the camera's registers over GVCP.
    CHECK(fake_register(fake, ARV_FAKE_CAMERA_REGISTER_PIXEL_FORMAT) == ARV_PIXEL_FORMAT_MONO_8);
    CHECK(fake_register(fake, ARV_FAKE_CAMERA_REGISTER_EXPOSURE_TIME_US) == static_cast<std::uint32_t>(exposure_us));
    CHECK(fake_register(fake, ARV_FAKE_CAMERA_REGISTER_ACQUISITION) == 1);

    std::uint64_t last_counter = 0;
    std::int64_t last_receive = 0;
    for (int i = 0; i < 3; ++i) {
      const CameraFrame frame = source->grab(2000);
      CHECK(frame.width == ARV_FAKE_CAMERA_WIDTH_DEFAULT);
      CHECK(frame.height == ARV_FAKE_CAMERA_HEIGHT_DEFAULT);
      REQUIRE(frame.pixels.size() == static_cast<std::size_t>(frame.width) * static_cast<std::size_t>(frame.height));
      CHECK(mono8_mismatches(frame, exposure_us) == 0);
      CHECK(frame.exposure_us == Approx(exposure_us));
      CHECK(frame.capture_ns > 0);
      CHECK(frame.host_receive_ns > last_receive);
      if (i > 0) CHECK(frame.counter != last_counter);  // a new frame each grab (16-bit GVSP block id)
      last_counter = frame.counter;
      last_receive = frame.host_receive_ns;
    }
    const CameraStatus status = source->status();
    CHECK(status.frames == 3);
    // frames_bad may be > 0 here: on a loaded machine loopback drops GVSP packets when Aravis's
    // receive thread is late (the default socket buffer, 208 KiB, is less than one 256 KiB frame).
    CHECK(status.timeouts == 0);
    CHECK(status.last_error.empty());
    source->deactivate();
    CHECK(source->status().state == CameraState::inactive);
    // AcquisitionStop goes out on the driver's releasing thread, at once for a camera that answers.
    const auto t0 = std::chrono::steady_clock::now();
    while (fake_register(fake, ARV_FAKE_CAMERA_REGISTER_ACQUISITION) != 0 && elapsed_ms(t0) < 1000)
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    CHECK(fake_register(fake, ARV_FAKE_CAMERA_REGISTER_ACQUISITION) == 0);
  }
}

TEST_CASE("aravis source: Mono16 when the camera has no Mono8, the top byte kept", "[camera][aravis][integration]") {
  // The fake's own GenICam description without the Mono8 entry: a 16-bit-only camera.
  std::string xml = FakeGigECamera::builtin_genicam_xml();
  const auto entry = xml.find("<EnumEntry Name=\"Mono8\"");
  REQUIRE(entry != std::string::npos);
  const std::string end_tag = "</EnumEntry>";
  const auto end = xml.find(end_tag, entry);
  REQUIRE(end != std::string::npos);
  xml.erase(entry, end + end_tag.size() - entry);
  const test::TempDir dir("aravis-mono16");
  const std::string path = dir.path() + "/mono16-only.xml";
  std::ofstream(path) << xml;

  FakeGigECamera fake({.genicam_xml_path = path});
  auto source = make_camera_source(aravis_settings("127.0.0.1", 10000));
  source->activate();
  REQUIRE(source->status().state == CameraState::connected);
  CHECK(fake_register(fake, ARV_FAKE_CAMERA_REGISTER_PIXEL_FORMAT) == ARV_PIXEL_FORMAT_MONO_16);
  const CameraFrame frame = source->grab(2000);
  REQUIRE(frame.pixels.size() == 512u * 512u);
  std::size_t bad = 0;
  for (int v = 0; v < frame.height; ++v)
    for (int u = 0; u < frame.width; ++u)
      if (frame.at(u, v) != (fake_camera_mono16(static_cast<std::uint32_t>(u), static_cast<std::uint32_t>(v),
                                                frame.counter, 10000) >> 8))
        ++bad;
  CHECK(bad == 0);
}

TEST_CASE("aravis source: the camera goes away (timeout, link dropped), cannot be opened, comes back",
          "[camera][aravis][integration]") {
  FakeGigECamera fake;
  auto source = make_camera_source(aravis_settings("127.0.0.1"));
  source->activate();
  REQUIRE(source->status().state == CameraState::connected);
  REQUIRE_NOTHROW(source->grab(2000));

  fake.stop();
  // A frame already on its way when the camera went is still a good frame: let it land.
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  auto t0 = std::chrono::steady_clock::now();
  CHECK_THROWS_WITH(source->grab(500), Contains("camera aravis 127.0.0.1: no frame within the timeout"));
  const double timeout_ms = elapsed_ms(t0);
  CHECK(timeout_ms >= 450);
  CHECK(timeout_ms < 1500);  // the grab's own timeout, not Aravis's GVCP retries
  CameraStatus status = source->status();
  CHECK(status.timeouts == 1);
  CHECK(status.state == CameraState::disconnected);
  CHECK_THAT(status.last_error, Contains("no frame within the timeout"));

  // The next grab connects again and nobody answers GVCP: within its timeout either the old
  // connection's release (Aravis retrying on its own thread) or the open fails.
  t0 = std::chrono::steady_clock::now();
  CHECK_THROWS_WITH(source->grab(500), Contains("camera aravis 127.0.0.1: ") &&
                                           (Contains("still being released") || Contains("cannot open")));
  CHECK(elapsed_ms(t0) < 3500);  // the open alone is Aravis's GVCP retries, ~2.5 s
  CHECK(source->status().state == CameraState::disconnected);
  CHECK(source->status().timeouts == 1);

  fake.start();
  const CameraFrame frame = source->grab(2000);
  CHECK(mono8_mismatches(frame, 2000) == 0);
  status = source->status();
  CHECK(status.state == CameraState::connected);
  CHECK(status.connects == 2);
  CHECK(status.frames == 2);
  CHECK_THAT(status.last_error, Contains("released") || Contains("cannot open"));  // kept after recovery
}

TEST_CASE("aravis source: wrong address or device id, empty address", "[camera][aravis][integration]") {
  FakeGigECamera fake;  // a camera is there, at another address
  for (const std::string address : {"127.0.0.9", "NoSuchVendor-NoSuchCamera-42"}) {
    CAPTURE(address);
    auto source = make_camera_source(aravis_settings(address));
    REQUIRE_NOTHROW(source->activate());  // as the sim source: kept in the status, retried by grab
    CameraStatus status = source->status();
    CHECK(status.state == CameraState::disconnected);
    CHECK_THAT(status.last_error, Contains("camera aravis " + address + ": cannot open"));
    CHECK(status.connects == 0);
    CHECK_THROWS_AS(source->grab(500), DeviceError);
  }
  CHECK_THROWS_AS(make_camera_source(aravis_settings("")), ConfigError);
  CameraSourceSettings zero_exposure = aravis_settings("127.0.0.1", 0);
  CHECK_THROWS_WITH(make_camera_source(zero_exposure), Contains("exposure_us"));
  // An exposure the camera refuses (its range is 10 us .. 10 s): a clear cause, no frames.
  auto source = make_camera_source(aravis_settings("127.0.0.1", 20e6));
  source->activate();
  CHECK(source->status().state == CameraState::disconnected);
  CHECK_THAT(source->status().last_error, Contains("exposure_us") && Contains("outside the camera's range"));
}

TEST_CASE("aravis source: frames not in the format that was set are counted bad; none good is a timeout",
          "[camera][aravis][integration]") {
  FakeGigECamera fake;
  auto source = make_camera_source(aravis_settings("127.0.0.1"));
  source->activate();
  REQUIRE_NOTHROW(source->grab(2000));
  // Behind the driver's back: Mono16 at half the width (same payload, so the camera still sends).
  REQUIRE(arv_fake_camera_write_register(fake.registers(), ARV_FAKE_CAMERA_REGISTER_WIDTH, 256));
  REQUIRE(arv_fake_camera_write_register(fake.registers(), ARV_FAKE_CAMERA_REGISTER_PIXEL_FORMAT,
                                         ARV_PIXEL_FORMAT_MONO_16));
  std::this_thread::sleep_for(std::chrono::milliseconds(100));  // frames taken before the change land
  CHECK_THROWS_WITH(source->grab(600), Contains("no good frame within the timeout") &&
                                           Contains("pixel format 0x01100007 (set: 0x01080001), 256x512"));
  const CameraStatus status = source->status();
  CHECK(status.frames_bad >= 1);  // 25 frames/s for 600 ms, fewer when the machine is loaded
  CHECK(status.timeouts == 1);
  CHECK(status.state == CameraState::disconnected);
  // Reconnecting sets Mono8 again; the camera keeps the width it was given.
  const CameraFrame frame = source->grab(3000);
  CHECK(frame.width == 256);
  CHECK(frame.height == 512);
  CHECK(mono8_mismatches(frame, 2000) == 0);
}

TEST_CASE("aravis source: a camera left acquiring by a connection that ended is stopped before it is set up",
          "[camera][aravis][integration]") {
  // What a grab that timed out leaves behind (no AcquisitionStop to a camera that may be gone),
  // or another host that lost the camera: acquisition on, the stream channel closed (port 0).
  // Aravis's fake camera then streams to port 0 and keeps that destination until it sees
  // AcquisitionStop or loses its controller; a driver that only starts acquisition again
  // would wait for frames that go nowhere.
  FakeGigECamera fake;
  arv_fake_camera_set_control_channel_privilege(fake.registers(), 2);
  REQUIRE(arv_fake_camera_write_register(fake.registers(), ARV_FAKE_CAMERA_REGISTER_ACQUISITION, 1));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // the fake's thread wakes every 100 ms
  auto source = make_camera_source(aravis_settings("127.0.0.1"));
  source->activate();
  REQUIRE(source->status().state == CameraState::connected);
  const CameraFrame frame = source->grab(2000);
  CHECK(mono8_mismatches(frame, 2000) == 0);
  CHECK(fake_register(fake, ARV_FAKE_CAMERA_REGISTER_ACQUISITION) == 1);
  CHECK(source->status().timeouts == 0);
}

TEST_CASE("aravis source: a camera that stops answering loses the control channel during a long grab",
          "[camera][aravis][integration]") {
  FakeGigECamera fake;
  auto source = make_camera_source(aravis_settings("127.0.0.1"));
  source->activate();
  REQUIRE_NOTHROW(source->grab(2000));
  fake.stop();
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  // Aravis's heartbeat thread notices before a 20 s timeout would end the grab.
  const auto t0 = std::chrono::steady_clock::now();
  CHECK_THROWS_WITH(source->grab(20000), Contains("camera aravis 127.0.0.1: control channel lost"));
  const double lost_after_ms = elapsed_ms(t0);
  CAPTURE(lost_after_ms);
  CHECK(lost_after_ms < 15000);
  CHECK(source->status().state == CameraState::disconnected);
  CHECK(source->status().timeouts == 0);
}

TEST_CASE("aravis source: deactivate from another thread ends a grab in progress", "[camera][aravis][integration]") {
  FakeGigECamera fake;
  auto source = make_camera_source(aravis_settings("127.0.0.1"));
  source->activate();
  REQUIRE_NOTHROW(source->grab(2000));
  fake.stop();  // nothing more comes: the grab below would wait its whole 10 s
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  auto grabbing = std::async(std::launch::async, [&] { return source->grab(10000); });
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  const auto t0 = std::chrono::steady_clock::now();
  source->deactivate();
  CHECK_THROWS_WITH(grabbing.get(), Contains("deactivated during grab"));
  CHECK(elapsed_ms(t0) < 200);
  CHECK(source->status().state == CameraState::inactive);
}

}  // namespace
}  // namespace pelletcell::camera
