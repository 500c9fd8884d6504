// The replay camera source over a directory written here: frames in name order with counter,
// exposure and receipt stamp; the end of the files; loop; bad directories; the aravis driver
// refused with the reason; settings from the cell file.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>

#include "core/common/error.h"
#include "core/config/config_loader.h"
#include "hal/camera/camera_source.h"
#include "hal/camera/image_files.h"
#include "hal/llt_scanner/socket_util.h"
#include "tests/camera/temp_dir.h"

using namespace pelletcell;
using namespace pelletcell::camera;
using Catch::Matchers::Contains;

namespace {

CameraFrame flat(int width, int height, std::uint8_t value) {
  CameraFrame frame;
  frame.width = width;
  frame.height = height;
  frame.pixels.assign(static_cast<std::size_t>(width * height), value);
  return frame;
}

CameraSourceSettings replay_settings(const std::string& dir) {
  CameraSourceSettings s;
  s.driver = "replay";
  s.replay_dir = dir;
  s.exposure_us = 750;
  return s;
}

}  // namespace

TEST_CASE("replay gives the directory's frames in name order, then says it has no more", "[camera][replay]") {
  const test::TempDir dir("camera-replay");
  write_image_file(dir.path() + "/frame_002.png", flat(6, 4, 20));
  write_image_file(dir.path() + "/frame_001.pgm", flat(6, 4, 10));
  write_image_file(dir.path() + "/frame_003.pgm", flat(5, 3, 30));
  std::ofstream(dir.path() + "/notes.txt") << "not a frame";

  auto source = make_camera_source(replay_settings(dir.path()));
  CHECK(source->status().state == CameraState::inactive);
  CHECK_THROWS_WITH(source->grab(100), Contains("camera replay " + dir.path()) && Contains("not active"));
  source->activate();
  CHECK(source->status().state == CameraState::connected);
  const std::int64_t before = scanner::monotonic_ns();
  std::vector<CameraFrame> frames;
  for (int i = 0; i < 3; ++i) frames.push_back(source->grab(100));
  CHECK(frames[0].at(0, 0) == 10);
  CHECK(frames[1].at(5, 3) == 20);
  CHECK(frames[2].width == 5);
  CHECK(frames[2].at(4, 2) == 30);
  for (int i = 0; i < 3; ++i) {
    CHECK(frames[static_cast<std::size_t>(i)].counter == static_cast<std::uint64_t>(i + 1));
    CHECK(frames[static_cast<std::size_t>(i)].exposure_us == 750);
    CHECK(frames[static_cast<std::size_t>(i)].host_receive_ns >= before);
  }
  CHECK(frames[2].host_receive_ns >= frames[0].host_receive_ns);
  CHECK_THROWS_AS(source->grab(100), DeviceError);
  CHECK_THAT(source->status().last_error, Contains("no more frames (3 replayed)"));
  CHECK(source->status().frames == 3);
  source->deactivate();
  CHECK(source->status().state == CameraState::inactive);
}

TEST_CASE("replay with loop starts again after the last file", "[camera][replay]") {
  const test::TempDir dir("camera-replay-loop");
  write_image_file(dir.path() + "/a.pgm", flat(2, 2, 1));
  write_image_file(dir.path() + "/b.pgm", flat(2, 2, 2));
  CameraSourceSettings settings = replay_settings(dir.path());
  settings.replay_loop = true;
  auto source = make_camera_source(settings);
  source->activate();
  std::vector<int> seen;
  for (int i = 0; i < 5; ++i) seen.push_back(source->grab(100).at(1, 1));
  CHECK(seen == std::vector<int>{1, 2, 1, 2, 1});
}

TEST_CASE("a replay file that does not decode is a FileFormatError naming it", "[camera][replay]") {
  const test::TempDir dir("camera-replay-bad");
  std::ofstream(dir.path() + "/broken.pgm") << "P5 4 4 255\nshort";
  auto source = make_camera_source(replay_settings(dir.path()));
  source->activate();
  CHECK_THROWS_WITH(source->grab(100), Contains("broken.pgm") && Contains("pixel bytes"));
}

TEST_CASE("replay refuses a missing, empty or unset directory at configure", "[camera][replay]") {
  const test::TempDir dir("camera-replay-empty");
  CHECK_THROWS_WITH(make_camera_source(replay_settings(dir.path())), Contains("no .pgm or .png files"));
  CHECK_THROWS_WITH(make_camera_source(replay_settings(dir.path() + "/gone")), Contains("not a directory"));
  CHECK_THROWS_WITH(make_camera_source(replay_settings("")), Contains("replay_dir is empty"));
}

#ifdef PELLETCELL_WITH_ARAVIS
TEST_CASE("the aravis driver is built: settings checked at configure, nothing opened before activate", "[camera]") {
  CameraSourceSettings settings;
  settings.driver = "aravis";
  CHECK_THROWS_WITH(make_camera_source(settings), Contains("camera.address is empty"));
  settings.address = "192.0.2.77";  // TEST-NET-1: nobody; configure must not try it
  const auto source = make_camera_source(settings);
  CHECK(source->status().state == CameraState::inactive);
  CHECK(source->status().connects == 0);
  CHECK(device_name(settings) == "camera aravis 192.0.2.77");
  CHECK_THROWS_WITH(source->grab(100), Contains("camera aravis 192.0.2.77: grab() while not active"));
  settings.driver = "usb";
  CHECK_THROWS_AS(make_camera_source(settings), ConfigError);
}
#else
TEST_CASE("the aravis driver is refused: this build has no Aravis", "[camera]") {
  CameraSourceSettings settings;
  settings.driver = "aravis";
  CHECK_THROWS_AS(make_camera_source(settings), DeviceError);
  CHECK_THROWS_WITH(make_camera_source(settings), Contains("built without Aravis"));
  settings.driver = "usb";
  CHECK_THROWS_AS(make_camera_source(settings), ConfigError);
}
#endif

TEST_CASE("sim source settings are checked at configure", "[camera]") {
  CameraSourceSettings settings;
  settings.driver = "sim";
  settings.address = "127.0.0.1";
  settings.port = 0;
  CHECK_THROWS_WITH(make_camera_source(settings), Contains("port is 0"));
  settings.port = 32002;
  settings.timeout_ms = 0;
  CHECK_THROWS_WITH(make_camera_source(settings), Contains("timeout_ms"));
  settings.timeout_ms = 100;
  settings.address = "";
  CHECK_THROWS_WITH(make_camera_source(settings), Contains("address is empty"));
}

TEST_CASE("camera source settings come from the cell file", "[camera]") {
  const CellConfig config = load_cell_config(std::string(PELLETCELL_SOURCE_DIR) + "/config/sim-cell.yaml");
  const CameraSourceSettings s = settings_from(config.camera);
  CHECK(s.driver == config.camera.driver);
  CHECK(s.address == config.camera.address);
  CHECK(s.port == config.camera.port);
  CHECK(s.timeout_ms == config.camera.timeout_ms);
  CHECK(s.exposure_us == config.camera.exposure_us);
  CHECK(device_name(s) == "camera " + config.camera.address + ":" + std::to_string(config.camera.port));
}
