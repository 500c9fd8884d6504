// The daemon's wiring of the camera picture per scan, with the real pieces: RunArtifacts asks
// the CameraLink (as pelletcelld does), which grabs from the CameraStreamServer on loopback.
// The picture of a scan is the server's picture after that scan, not the one from before it.
#include <catch2/catch.hpp>
#include <chrono>
#include <filesystem>
#include <thread>
#include <unistd.h>

#include "daemon/artifacts/artifact_observer.h"
#include "daemon/devices/camera_link.h"
#include "hal/camera/image_files.h"
#include "tests/daemon_camera/camera_test_server.h"

using namespace pelletcell;
namespace fs = std::filesystem;

TEST_CASE("scan picture through the camera link: camera_NNN.png is the frame served after the scan") {
  const fs::path dir = fs::temp_directory_path() / ("pelletcell_camera_scan_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  testing::PatternCamera cam;
  cam.width = 1280;
  cam.height = 1024;
  cam.shift = 1;
  devices::CameraLinkSettings settings;
  settings.enabled = true;
  settings.source.address = "127.0.0.1";
  settings.source.port = cam.port();
  settings.source.timeout_ms = 2000;
  settings.idle_grab_interval_ms = 60000;  // only the first grab and the asked ones
  devices::CameraLink link;
  link.start(settings);
  BinSpec bin;
  bin.x_min_mm = 440, bin.x_max_mm = 560, bin.y_min_mm = -40, bin.y_max_mm = 40;
  bin.floor_z_mm = 100, bin.wall_height_mm = 60;
  {
    artifacts::RunArtifacts run(dir.string(), bin, [&](std::int64_t after_ns) { return link.grab_fresh(after_ns, 4000); });
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (!link.latest() && std::chrono::steady_clock::now() < deadline) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    REQUIRE(link.latest().has_value());  // an old frame (shift 1) is there: the scan must not get it
    cam.shift = 2;
    run.on_scan(4, {}, {}, {});
    run.flush();
    CHECK(run.camera_pictures_written() == 1);
  }
  const camera::CameraFrame picture = camera::read_image_file((dir / "camera_004.png").string());
  CHECK(picture.width == 1280);
  CHECK(picture.height == 1024);
  CHECK(picture.pixels == testing::pattern_frame(1280, 1024, 2).pixels);
  fs::remove_all(dir);
}
