// The run artifacts' camera picture per scan with a camera given as a function: camera_NNN.png
// decodes to the frame pixel for pixel, the frame asked for is one taken after on_scan, no
// frame means no picture (the scan files are written all the same), no camera means no call.
#include <catch2/catch.hpp>
#include <chrono>
#include <filesystem>
#include <mutex>
#include <unistd.h>

#include "daemon/artifacts/artifact_observer.h"
#include "hal/camera/image_files.h"
#include "tests/daemon_camera/camera_test_server.h"

using namespace pelletcell;
namespace fs = std::filesystem;

namespace {

std::int64_t steady_now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

BinSpec small_bin() {
  BinSpec bin;
  bin.x_min_mm = 440, bin.x_max_mm = 560, bin.y_min_mm = -40, bin.y_max_mm = 40;
  bin.floor_z_mm = 100, bin.wall_height_mm = 60;
  return bin;
}

struct TempDir {
  fs::path path = fs::temp_directory_path() / ("pelletcell_camera_artifacts_" + std::to_string(::getpid()));
  TempDir() { fs::remove_all(path); }
  ~TempDir() { fs::remove_all(path); }
};

}  // namespace

TEST_CASE("run artifacts: a scan with a camera frame writes camera_NNN.png, pixel for pixel") {
  TempDir dir;
  std::mutex mutex;
  std::vector<std::int64_t> asked;
  artifacts::RunArtifacts run(dir.path.string(), small_bin(), [&](std::int64_t after_ns) {
    const std::lock_guard lock(mutex);
    asked.push_back(after_ns);
    return std::optional(testing::pattern_frame(320, 200, static_cast<int>(asked.size())));
  });
  const std::int64_t before_ns = steady_now_ns();
  run.on_scan(7, {}, {}, {});
  const std::int64_t after_ns = steady_now_ns();
  run.on_scan(12, {}, {}, {});
  run.flush();
  CHECK(run.scans_written() == 2);
  CHECK(run.camera_pictures_written() == 2);
  REQUIRE(asked.size() == 2);
  // The frame wanted is one begun after the scan was reported, not an older one.
  CHECK(asked[0] >= before_ns);
  CHECK(asked[0] <= after_ns);
  CHECK(asked[1] >= asked[0]);

  const camera::CameraFrame seven = camera::read_image_file((dir.path / "camera_007.png").string());
  CHECK(seven.width == 320);
  CHECK(seven.height == 200);
  CHECK(seven.pixels == testing::pattern_frame(320, 200, 1).pixels);
  const camera::CameraFrame twelve = camera::read_image_file((dir.path / "camera_012.png").string());
  CHECK(twelve.pixels == testing::pattern_frame(320, 200, 2).pixels);
  CHECK(fs::exists(dir.path / "scan_007.png"));
  CHECK(fs::exists(dir.path / "scan_012.ply"));
}

TEST_CASE("run artifacts: no camera frame -> no camera picture, the scan files still written") {
  TempDir dir;
  int calls = 0;
  {
    artifacts::RunArtifacts run(dir.path.string(), small_bin(), [&](std::int64_t) {
      ++calls;
      return std::optional<camera::CameraFrame>();
    });
    run.on_scan(3, {}, {}, {});
    run.flush();
    CHECK(run.scans_written() == 1);
    CHECK(run.camera_pictures_written() == 0);
  }
  CHECK(calls == 1);
  CHECK(fs::exists(dir.path / "scan_003.png"));
  CHECK_FALSE(fs::exists(dir.path / "camera_003.png"));
}

TEST_CASE("run artifacts: a camera that throws costs the picture, not the scan") {
  TempDir dir;
  artifacts::RunArtifacts run(dir.path.string(), small_bin(),
                              [](std::int64_t) -> std::optional<camera::CameraFrame> { throw std::runtime_error("boom"); });
  run.on_scan(1, {}, {}, {});
  run.flush();
  CHECK(run.scans_written() == 1);
  CHECK(run.camera_pictures_written() == 0);
  CHECK_FALSE(fs::exists(dir.path / "camera_001.png"));
}

TEST_CASE("run artifacts: without a camera no camera file is written") {
  TempDir dir;
  artifacts::RunArtifacts run(dir.path.string(), small_bin());
  run.on_scan(0, {}, {}, {});
  run.flush();
  CHECK(run.camera_pictures_written() == 0);
  CHECK(fs::exists(dir.path / "scan_000.png"));
  CHECK_FALSE(fs::exists(dir.path / "camera_000.png"));
}

TEST_CASE("camera picture file: name from the scan index, a frame that cannot be written is a FileFormatError") {
  TempDir dir;
  fs::create_directories(dir.path);
  const auto frame = testing::pattern_frame(16, 8, 0);
  CHECK(artifacts::write_camera_picture(dir.path.string(), 42, frame) == (dir.path / "camera_042.png").string());
  CHECK_THROWS(artifacts::write_camera_picture((dir.path / "missing").string(), 1, frame));
}
