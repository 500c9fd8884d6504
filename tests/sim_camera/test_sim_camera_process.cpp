// pelletcell-sim serving the camera as a process (--camera-listen), and pelletctl camera-grab
// against it: READY names the camera port; a grabbed frame is the configured size and shows
// pellets brighter than the floor; the CLI writes a PNG that reads back as the frame, prints
// JSON, and fails with the documented exit codes. Waits are bounded; nothing asserts a speed.
#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <thread>

#include "core/config/config_loader.h"
#include "hal/camera/camera_source.h"
#include "hal/camera/image_files.h"
#include "tests/camera/temp_dir.h"
#include "tests/support/child_process.h"

using pelletcell::test::ChildProcess;

namespace fs = std::filesystem;
using namespace pelletcell;
using Catch::Matchers::Contains;

namespace {

const std::string kSim = PELLETCELL_BINARY_DIR "/sim_hal/cell_server/pelletcell-sim";
const std::string kPelletctl = PELLETCELL_BINARY_DIR "/tools/pelletctl/pelletctl";
const std::string kConfig = PELLETCELL_SOURCE_DIR "/config/sim-cell.yaml";

std::string slurp(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  REQUIRE(at != std::string::npos);
  return text.replace(at, from.size(), to);
}

// A UDP port nobody listens on for the sim robot's telegrams (not the default 49152 a daemon
// under test elsewhere may be bound to): bound here and kept for the test's duration.
struct UdpSink {
  int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  std::uint16_t port = 0;
  UdpSink() {
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    REQUIRE(::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0);
    socklen_t len = sizeof a;
    ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
    port = ntohs(a.sin_port);
  }
  ~UdpSink() { ::close(fd); }
};


struct CliRun {
  int exit_code;
  std::string out, err;
};

CliRun pelletctl(const std::vector<std::string>& args, const fs::path& dir) {
  ChildProcess child(kPelletctl, args, dir / "cli.err");
  std::string out = child.read_all(std::chrono::seconds(30));
  const int code = child.wait_exit(std::chrono::seconds(10));
  return {code, out, slurp(dir / "cli.err")};
}

}  // namespace

TEST_CASE("pelletcell-sim --camera-listen serves frames of the pile; pelletctl camera-grab writes one",
          "[sim_camera][process][integration]") {
  const test::TempDir dir("sim-camera-process");
  const fs::path root(dir.path());
  UdpSink robot_sink;
  std::ofstream(root / "cell.yaml") << replaced(slurp(kConfig), "rsi_port: 49152", "rsi_port: " + std::to_string(robot_sink.port));
  ChildProcess sim(kSim,
            {"--config", (root / "cell.yaml").string(), "--pellets", "10", "--seed", "4", "--modbus-listen", "127.0.0.1:0",
             "--scanner-listen", "127.0.0.1:0", "--camera-listen", "127.0.0.1:0"},
            root / "sim.err");
  const std::string ready = sim.read_line(std::chrono::seconds(60));
  INFO("sim stderr: " << slurp(root / "sim.err"));
  std::smatch m;
  REQUIRE(std::regex_match(ready, m, std::regex(R"(READY rsi=\S+ modbus=\S+ scanner=\S+ camera=127\.0\.0\.1:(\d+))")));
  const std::string camera_port = m[1];

  const CellConfig config = load_cell_config(kConfig);
  camera::CameraSourceSettings settings = camera::settings_from(config.camera);
  settings.port = static_cast<std::uint16_t>(std::stoi(camera_port));
  auto source = camera::make_camera_source(settings);
  source->activate();
  const camera::CameraFrame frame = source->grab(5000);
  CHECK(frame.width == config.camera.width_px);
  CHECK(frame.height == config.camera.height_px);
  // Ten pellets in the bin: some pixels are pellet tops (albedo 0.85), most are floor (0.30).
  const auto bright = std::count_if(frame.pixels.begin(), frame.pixels.end(), [](std::uint8_t p) { return p > 150; });
  CHECK(bright > 500);
  CHECK(frame.at(5, 5) < 100);  // the floor far from the bin

  const fs::path png = root / "frame.png";
  const CliRun grab = pelletctl({"camera-grab", "--config", kConfig, "--address", "127.0.0.1:" + camera_port, "--out",
                                 png.string(), "--json"},
                                root);
  INFO("cli stderr: " << grab.err);
  REQUIRE(grab.exit_code == 0);
  const auto json = nlohmann::json::parse(grab.out);
  CHECK(json["width"] == config.camera.width_px);
  CHECK(json["counter"].get<std::uint64_t>() > frame.counter);
  const camera::CameraFrame written = camera::read_image_file(png.string());
  CHECK(written.width == frame.width);
  CHECK(written.pixels == frame.pixels);  // nothing moved: the sim robot stands still without a daemon

  REQUIRE(::kill(sim.pid(), SIGTERM) == 0);
  CHECK(sim.wait_exit(std::chrono::seconds(10)) == 0);
  CHECK_THAT(slurp(root / "sim.err"), Contains("camera: 2 frames rendered, 2 sent"));
}

TEST_CASE("pelletcell-sim refuses a bad --camera-listen with the usage (exit 2)", "[sim_camera][process][integration]") {
  const test::TempDir dir("sim-camera-args");
  const fs::path root(dir.path());
  for (const char* bad : {"nowhere", "127.0.0.1:70000", "127.0.0.1:x"}) {
    ChildProcess sim(kSim, {"--config", kConfig, "--camera-listen", bad}, root / "err");
    CHECK(sim.wait_exit(std::chrono::seconds(10)) == 2);
    CHECK_THAT(slurp(root / "err"), Contains("--camera-listen") && Contains("usage"));
  }
}

TEST_CASE("pelletctl camera-grab: unreachable camera, bad address, aravis, replay", "[sim_camera][process][integration]") {
  const test::TempDir dir("camera-grab-cli");
  const fs::path root(dir.path());
  const CliRun nobody = pelletctl({"camera-grab", "--config", kConfig, "--address", "127.0.0.1:1", "--out",
                                   (root / "x.png").string(), "--timeout-ms", "500"},
                                  root);
  CHECK(nobody.exit_code == 1);
  CHECK_THAT(nobody.err, Contains("camera 127.0.0.1:1"));
  CHECK_FALSE(fs::exists(root / "x.png"));

  CHECK(pelletctl({"camera-grab", "--config", kConfig, "--address", "nowhere", "--out", "x.png"}, root).exit_code == 2);
  CHECK(pelletctl({"camera-grab", "--config", kConfig}, root).exit_code == 2);

  const std::string base = slurp(kConfig);
  std::ofstream(root / "aravis.yaml") << replaced(base, "  driver: sim\n  address: 127.0.0.1\n  port: 32002",
                                                   "  driver: aravis\n  address: 127.0.0.9\n  port: 32002");
  // Nobody at 127.0.0.9 (tests/camera's fake GigE camera, if running, is at 127.0.0.1).
  const CliRun aravis = pelletctl({"camera-grab", "--config", (root / "aravis.yaml").string(), "--out", "a.png"}, root);
  CHECK(aravis.exit_code == 1);
  CHECK_THAT(aravis.err, Contains("built without Aravis") || Contains("camera aravis 127.0.0.9: cannot open"));
  CHECK_FALSE(fs::exists(root / "a.png"));

  fs::create_directories(root / "frames");
  camera::CameraFrame tiny;
  tiny.width = 3;
  tiny.height = 2;
  tiny.pixels = {1, 2, 3, 4, 5, 6};
  camera::write_image_file((root / "frames" / "f1.pgm").string(), tiny);
  std::string replay = replaced(base, "  driver: sim\n  address: 127.0.0.1\n  port: 32002",
                                "  driver: replay\n  address: 127.0.0.1\n  port: 32002");
  replay = replaced(replay, "replay_dir: \"\"", "replay_dir: " + (root / "frames").string());
  std::ofstream(root / "replay.yaml") << replay;
  const CliRun replayed = pelletctl(
      {"camera-grab", "--config", (root / "replay.yaml").string(), "--out", (root / "r.pgm").string()}, root);
  INFO(replayed.err);
  CHECK(replayed.exit_code == 0);
  CHECK_THAT(replayed.out, Contains("3 x 2 from camera replay"));
  CHECK(camera::read_image_file((root / "r.pgm").string()).pixels == tiny.pixels);

  const fs::path empty = root / "empty";
  fs::create_directories(empty);
  std::ofstream(root / "empty.yaml") << replaced(replay, (root / "frames").string(), empty.string());
  CHECK(pelletctl({"camera-grab", "--config", (root / "empty.yaml").string(), "--out", "e.png"}, root).exit_code == 3);
}
