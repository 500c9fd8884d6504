// The daemon's camera link against the real CameraStreamServer on loopback: it connects and
// frames flow with the server's pixels; a stopped server makes it reconnecting with the cause,
// a restarted one connected again; grab_fresh gives a frame begun after the asked time; a
// disabled camera makes no source and no request; a source that cannot be made is faulted.
// Waits are bounded polls; nothing asserts a speed.
#include <catch2/catch.hpp>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <functional>
#include <thread>

#include "core/common/error.h"
#include "daemon/devices/camera_link.h"
#include "hal/camera/image_files.h"
#include "tests/daemon_camera/camera_test_server.h"

using namespace pelletcell;
using namespace pelletcell::devices;
using pelletcell::testing::PatternCamera;
using pelletcell::testing::pattern_frame;

namespace {

bool eventually(const std::function<bool()>& condition, double timeout_s = 10) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < deadline) {
    if (condition()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return condition();
}

CameraLinkSettings sim_settings(std::uint16_t port) {
  CameraLinkSettings s;
  s.enabled = true;
  s.source.driver = "sim";
  s.source.address = "127.0.0.1";
  s.source.port = port;
  s.source.timeout_ms = 500;
  s.idle_grab_interval_ms = 100;
  s.backoff_min_ms = 20;
  s.backoff_max_ms = 200;
  return s;
}

}  // namespace

TEST_CASE("camera link: connects, frames carry the server's pixels, grab_fresh waits for a newer one") {
  PatternCamera cam;
  cam.shift = 5;
  CameraLink link;
  link.start(sim_settings(cam.port()));
  REQUIRE(eventually([&] { return link.status().state == CameraLinkState::connected; }));
  const CameraLinkStatus status = link.status();
  CHECK(status.device == "camera 127.0.0.1:" + std::to_string(cam.port()));
  CHECK(status.width == 64);
  CHECK(status.height == 48);
  CHECK(status.frames >= 1);
  REQUIRE(status.latest_age_ms.has_value());
  const auto first = link.latest();
  REQUIRE(first.has_value());
  CHECK(first->pixels == pattern_frame(64, 48, 5).pixels);

  // The picture changes; a frame asked for after the change must show it.
  cam.shift = 9;
  const std::int64_t asked_ns = CameraLink::now_ns();
  const auto fresh = link.grab_fresh(asked_ns, 3000);
  REQUIRE(fresh.has_value());
  CHECK(fresh->pixels == pattern_frame(64, 48, 9).pixels);
  CHECK(fresh->host_receive_ns >= asked_ns);
  CHECK(fresh->counter > first->counter);
  // Idle grabs keep latest() moving without anyone asking.
  const auto frames_then = link.status().frames;
  CHECK(eventually([&] { return link.status().frames >= frames_then + 2; }));
  link.stop();
  CHECK_FALSE(link.grab_fresh(CameraLink::now_ns(), 200).has_value());  // stopped: no wait
}

TEST_CASE("camera link: server stopped -> reconnecting with the cause; restarted -> connected again") {
  PatternCamera cam;
  const std::uint16_t port = cam.port();
  CameraLink link;
  link.start(sim_settings(port));
  REQUIRE(eventually([&] { return link.status().state == CameraLinkState::connected; }));

  cam.server->stop();
  REQUIRE(eventually([&] { return link.status().state == CameraLinkState::reconnecting; }));
  const CameraLinkStatus down = link.status();
  CHECK(down.failures >= 1);
  CHECK_THAT(down.last_error, Catch::Contains("127.0.0.1:" + std::to_string(port)));
  // The frame from before the outage is still there, but nothing fresh comes while it lasts.
  CHECK(link.latest().has_value());
  CHECK_FALSE(link.grab_fresh(CameraLink::now_ns(), 300).has_value());

  cam.shift = 77;
  cam.restart(port);
  REQUIRE(eventually([&] { return link.status().state == CameraLinkState::connected; }));
  const auto again = link.grab_fresh(CameraLink::now_ns(), 3000);
  REQUIRE(again.has_value());
  CHECK(again->pixels == pattern_frame(64, 48, 77).pixels);
  CHECK_FALSE(link.status().last_error.empty());  // kept after recovery
}

TEST_CASE("camera link: nothing listening -> connecting with the cause, grab_fresh bounded") {
  std::uint16_t port = 0;
  {
    PatternCamera probe;  // a port that was free a moment ago and is closed now
    port = probe.port();
  }
  CameraLink link;
  link.start(sim_settings(port));
  REQUIRE(eventually([&] { return link.status().failures >= 1; }));
  CHECK(link.status().state == CameraLinkState::connecting);
  CHECK_THAT(link.status().last_error, Catch::Contains("camera 127.0.0.1:" + std::to_string(port)));
  CHECK_FALSE(link.latest().has_value());
  CHECK_FALSE(link.grab_fresh(CameraLink::now_ns(), 200).has_value());
}

TEST_CASE("camera link: disabled -> state disabled, no source made, the server never asked") {
  PatternCamera cam;
  int sources_made = 0;
  CameraLink link([&](const camera::CameraSourceSettings& s) {
    ++sources_made;
    return camera::make_camera_source(s);
  });
  CameraLinkSettings settings = sim_settings(cam.port());
  settings.enabled = false;
  link.start(settings);
  CHECK(link.status().state == CameraLinkState::disabled);
  CHECK_FALSE(link.grab_fresh(CameraLink::now_ns(), 5000).has_value());  // at once, not after 5 s
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // time for idle grabs, had there been a thread
  CHECK(sources_made == 0);
  CHECK(cam.server->frames_rendered() == 0);
  CHECK(cam.server->clients() == 0);
  CHECK(link.status().state == CameraLinkState::disabled);
}

TEST_CASE("camera link: a source that cannot be made -> faulted with the driver's cause, not thrown") {
  CameraLinkSettings settings = sim_settings(1);
  settings.source.driver = "aravis";
  settings.source.address = "";  // refused with Aravis built (empty address) and without (no Aravis)
  CameraLink link;
  REQUIRE_NOTHROW(link.start(settings));
  CHECK(link.status().state == CameraLinkState::faulted);
  CHECK_THAT(link.status().last_error, Catch::Contains("Aravis"));
  CHECK_FALSE(link.grab_fresh(CameraLink::now_ns(), 5000).has_value());

  CameraLinkSettings bad = sim_settings(0);  // port 0: the sim source refuses the settings
  CameraLink refused;
  REQUIRE_NOTHROW(refused.start(bad));
  CHECK(refused.status().state == CameraLinkState::faulted);
  CHECK_THAT(refused.status().last_error, Catch::Contains("port"));
}

TEST_CASE("camera link settings from the cell file: enabled, driver, address and replay looping") {
  CameraSpec spec;
  spec.enabled = true;
  spec.driver = "replay";
  spec.replay_dir = "/tmp/frames";
  spec.timeout_ms = 750;
  const CameraLinkSettings s = camera_link_settings_from(spec);
  CHECK(s.enabled);
  CHECK(s.source.driver == "replay");
  CHECK(s.source.replay_dir == "/tmp/frames");
  CHECK(s.source.replay_loop);
  CHECK(s.source.timeout_ms == 750);
}

TEST_CASE("camera link: replay driver gives the files' pictures and loops past the last one") {
  const std::string dir =
      (std::filesystem::temp_directory_path() / ("pelletcell_link_replay_" + std::to_string(::getpid()))).string();
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  camera::write_image_file(dir + "/a.pgm", pattern_frame(32, 16, 1));
  camera::write_image_file(dir + "/b.png", pattern_frame(32, 16, 2));
  CameraLinkSettings settings;
  settings.enabled = true;
  settings.source.driver = "replay";
  settings.source.replay_dir = dir;
  settings.source.replay_loop = true;
  settings.idle_grab_interval_ms = 10;
  CameraLink link;
  link.start(settings);
  REQUIRE(eventually([&] { return link.status().frames >= 5; }));  // more grabs than files: it looped
  CHECK(link.status().state == CameraLinkState::connected);
  CHECK(link.status().failures == 0);
  const auto frame = link.grab_fresh(CameraLink::now_ns(), 3000);
  REQUIRE(frame.has_value());
  CHECK((frame->pixels == pattern_frame(32, 16, 1).pixels || frame->pixels == pattern_frame(32, 16, 2).pixels));
  link.stop();
  std::filesystem::remove_all(dir);
}
