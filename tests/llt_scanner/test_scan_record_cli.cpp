// pelletctl scan-record, run as a process against an in-process ProfileStreamServer that
// publishes at 500 Hz: the file it writes holds what was published; exit codes for failures.
#include <sys/wait.h>

#include <atomic>
#include <catch2/catch.hpp>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "hal/llt_scanner/profile_recording.h"
#include "sim_hal/scanner_stream/profile_stream_server.h"
#include "tests/llt_scanner/stream_rig.h"
#include "tests/support/command_run.h"

using namespace pelletcell;
namespace fs = std::filesystem;

namespace {

const std::string kPelletctl = PELLETCELL_BINARY_DIR "/tools/pelletctl/pelletctl";
const std::string kConfig = PELLETCELL_SOURCE_DIR "/config/sim-cell.yaml";

using test_support::Run;
using test_support::slurp;

fs::path work_dir() {
  const fs::path dir = fs::temp_directory_path() / ("scan-record-cli-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir;
}

Run scan_record(const std::string& arguments) {
  const fs::path dir = work_dir();
  const std::string command = kPelletctl + " scan-record --config " + kConfig + " " + arguments + " > " +
                              (dir / "out").string() + " 2> " + (dir / "err").string();
  const int status = std::system(command.c_str());
  return Run{WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(dir / "out"), slurp(dir / "err")};
}

// Publishes one profile every 2 ms while a client streams, counters 0, 1, 2, ...
struct PacedServer {
  PacedServer() : server("127.0.0.1", 0) {
    server.start();
    thread = std::thread([this] {
      std::uint32_t counter = 0;
      while (running) {
        if (server.streaming()) {
          server.publish(test::synthetic_profile(counter % 7, 256, counter));
          ++counter;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
      }
    });
  }
  ~PacedServer() {
    running = false;
    thread.join();
  }
  sim::ProfileStreamServer server;
  std::atomic<bool> running{true};
  std::thread thread;
};

}  // namespace

TEST_CASE("scan-record writes a recording of the stream", "[cli]") {
  PacedServer paced;
  const fs::path file = work_dir() / "sweep.pcpr";
  const Run run = scan_record("--scanner 127.0.0.1:" + std::to_string(paced.server.port()) +
                              " --profiles 100 --seconds 20 --mode full --json --out " + file.string());
  INFO(run.err);
  REQUIRE(run.exit_code == 0);
  const auto summary = nlohmann::json::parse(run.out);
  CHECK(summary["profiles"] == 100);
  CHECK(summary["mode"] == "full");
  CHECK(summary["lost"] == 0);
  const scanner::ProfileRecording recording = scanner::read_profile_recording(file.string());
  REQUIRE(recording.profiles.size() == 100);
  CHECK(recording.mode == ProfileTransferMode::full);
  for (std::size_t i = 1; i < recording.profiles.size(); ++i) {
    const Profile& profile = recording.profiles[i];
    CHECK(profile.stamp.counter == recording.profiles[i - 1].stamp.counter + 1);
    CHECK(profile.host_receive_ns >= recording.profiles[i - 1].host_receive_ns);  // one recv: same stamp
    // Published in partial_xz, stored in full: what crossed the wire, re-encoded without loss.
    CHECK(test::same_content(profile, test::as_transmitted(test::synthetic_profile(profile.stamp.counter % 7, 256,
                                                                                   profile.stamp.counter),
                                                           ProfileTransferMode::partial_xz)));
  }
  // 100 profiles at 500 Hz span about 0.2 s; the stamps must show that the time went by.
  CHECK(recording.profiles.back().host_receive_ns - recording.profiles.front().host_receive_ns > 100'000'000);
  const Run inspect = scan_record("--inspect " + file.string() + " --json");
  REQUIRE(inspect.exit_code == 0);
  CHECK(nlohmann::json::parse(inspect.out)["profiles"] == 100);
  fs::remove_all(work_dir());
}

TEST_CASE("scan-record failures have their exit codes", "[cli]") {
  const fs::path dir = work_dir();
  std::ofstream(dir / "garbage.pcpr") << "garbage";
  const Run bad_file = scan_record("--inspect " + (dir / "garbage.pcpr").string());
  CHECK(bad_file.exit_code == 3);
  CHECK_THAT(bad_file.err, Catch::Contains("byte offset"));
  CHECK(scan_record("--out").exit_code == 2);
  CHECK(scan_record("--out x --mode sideways").exit_code == 2);
  CHECK(scan_record("").exit_code == 2);
  std::uint16_t free_port = 0;
  {
    sim::ProfileStreamServer probe("127.0.0.1", 0);
    probe.start();
    free_port = probe.port();
  }
  const Run no_server = scan_record("--scanner 127.0.0.1:" + std::to_string(free_port) + " --out " +
                                    (dir / "none.pcpr").string());
  CHECK(no_server.exit_code == 1);
  CHECK_THAT(no_server.err, Catch::Contains("refused"));
  CHECK_FALSE(fs::exists(dir / "none.pcpr"));
  fs::remove_all(dir);
}
