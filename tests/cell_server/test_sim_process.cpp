// pelletcell-sim as a process: bad arguments and files give a message and a non-zero exit; good
// ones give the READY line, RSI telegrams at the configured address, a Modbus server, and on
// SIGTERM exit 0 with the truth file written. Waits are bounded; nothing asserts a duration.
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

#include "tests/support/child_process.h"

using pelletcell::test::ChildProcess;

namespace fs = std::filesystem;

namespace {

const std::string kSim = PELLETCELL_BINARY_DIR "/sim_hal/cell_server/pelletcell-sim";
const std::string kConfig = PELLETCELL_SOURCE_DIR "/config/sim-cell.yaml";

std::string slurp(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

struct TempDir {
  TempDir() : path(fs::temp_directory_path() / ("cell-server-" + std::to_string(::getpid()))) {
    fs::create_directories(path);
  }
  ~TempDir() { fs::remove_all(path); }
  fs::path path;
};


struct Run {
  int exit_code;
  std::string out, err;
};

Run run_sim(const std::vector<std::string>& args) {
  TempDir dir;
  ChildProcess child(kSim, args, dir.path / "err");
  Run run;
  run.exit_code = child.wait_exit(std::chrono::seconds(20));
  run.out = child.read_line(std::chrono::milliseconds(10));
  run.err = slurp(dir.path / "err");
  return run;
}

int bound_udp_socket(std::uint16_t& port) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  REQUIRE(::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0);
  socklen_t len = sizeof a;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  port = ntohs(a.sin_port);
  return fd;
}

std::uint16_t free_tcp_port() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
  socklen_t len = sizeof a;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  ::close(fd);
  return ntohs(a.sin_port);
}

bool tcp_connects(std::uint16_t port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = htons(port);
  const bool ok = ::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0;
  ::close(fd);
  return ok;
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  REQUIRE(at != std::string::npos);
  return text.replace(at, from.size(), to);
}

}  // namespace

TEST_CASE("pelletcell-sim: bad arguments and files are refused with a message", "[cell_server][process][integration]") {
  using Catch::Contains;
  const Run no_config = run_sim({"--pellets", "3"});
  CHECK(no_config.exit_code == 2);
  CHECK_THAT(no_config.err, Contains("--config is required") && Contains("usage: pelletcell-sim"));
  CHECK(no_config.out.empty());

  const Run unknown = run_sim({"--config", kConfig, "--speed", "9"});
  CHECK(unknown.exit_code == 2);
  CHECK_THAT(unknown.err, Contains("unknown argument '--speed'"));

  const Run missing = run_sim({"--config", "/nonexistent/cell.yaml"});
  CHECK(missing.exit_code == 3);
  CHECK_THAT(missing.err, Contains("/nonexistent/cell.yaml"));

  const Run bad_fault = run_sim({"--config", kConfig, "--pellets", "2", "--fault", "at soon slip"});
  CHECK(bad_fault.exit_code == 3);
  CHECK_THAT(bad_fault.err, Contains("--fault \"at soon slip\": seconds 'soon' is not a number"));

  const Run no_scene = run_sim({"--config", kConfig, "--scene", "/nonexistent/scene.json"});
  CHECK(no_scene.exit_code == 3);
  CHECK_THAT(no_scene.err, Contains("/nonexistent/scene.json"));

  const Run too_many = run_sim({"--config", kConfig, "--pellets", "100000"});
  CHECK(too_many.exit_code == 3);
  CHECK(too_many.out.empty());  // never READY
}

TEST_CASE("pelletcell-sim: READY, robot telegrams, Modbus, SIGTERM -> exit 0 and the truth file",
          "[cell_server][process][integration]") {
  TempDir dir;
  std::uint16_t rsi_port = 0;
  const int rsi_socket = bound_udp_socket(rsi_port);
  const std::uint16_t scanner_port = free_tcp_port();
  std::string config = slurp(kConfig);
  config = replaced(config, "rsi_port: 49152", "rsi_port: " + std::to_string(rsi_port));
  config = replaced(config, "port: 32001", "port: " + std::to_string(scanner_port));
  config = replaced(config, "rob_root: Rob", "rob_root: CellRob");  // robot.telegram names reach the robot
  std::ofstream(dir.path / "cell.yaml") << config;
  std::ofstream(dir.path / "faults.txt") << "# one of each trigger\nat 0.2 scanner_gap 3\non sealed 1 slip\n";
  const fs::path truth_path = dir.path / "truth.json";

  ChildProcess child(kSim, {"--config", (dir.path / "cell.yaml").string(), "--pellets", "5", "--seed", "2", "--modbus-listen",
               "127.0.0.1:0", "--faults", (dir.path / "faults.txt").string(), "--truth", truth_path.string(),
               "--rsi-restart-ms", "300"},
              dir.path / "err");
  const std::string ready = child.read_line(std::chrono::seconds(30));
  INFO("stderr: " << slurp(dir.path / "err"));
  std::smatch m;
  REQUIRE(std::regex_match(ready, m, std::regex(R"(READY rsi=127\.0\.0\.1:(\d+) modbus=127\.0\.0\.1:(\d+) scanner=127\.0\.0\.1:(\d+))")));
  CHECK(std::stoi(m[1]) == rsi_port);
  CHECK(std::stoi(m[3]) == scanner_port);
  const auto modbus_port = static_cast<std::uint16_t>(std::stoi(m[2]));
  CHECK(modbus_port != 0);
  CHECK(tcp_connects(modbus_port));

  // The simulated robot sends its telegrams where the config says the daemon listens.
  pollfd p{rsi_socket, POLLIN, 0};
  REQUIRE(::poll(&p, 1, 3000) == 1);
  char telegram[2048];
  const ssize_t n = ::recv(rsi_socket, telegram, sizeof telegram - 1, 0);
  REQUIRE(n > 0);
  CHECK_THAT(std::string(telegram, static_cast<std::size_t>(n)), Catch::Contains("<CellRob") && Catch::Contains("IPOC"));
  ::close(rsi_socket);

  // The scanner stream: after START, frames of the profile stream wire format arrive.
  {
    const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    a.sin_port = htons(scanner_port);
    REQUIRE(::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0);
    REQUIRE(::send(fd, "START\n", 6, 0) == 6);
    std::string header;
    pollfd q{fd, POLLIN, 0};
    while (header.size() < 24 && ::poll(&q, 1, 3000) == 1) {
      char chunk[24];
      const ssize_t got = ::recv(fd, chunk, 24 - header.size(), 0);
      if (got <= 0) break;
      header.append(chunk, static_cast<std::size_t>(got));
    }
    ::close(fd);
    REQUIRE(header.size() == 24);
    CHECK(header.substr(0, 4) == "PCPF");
  }

  // The first truth file is written within its 500 ms period.
  for (int i = 0; i < 300 && !fs::exists(truth_path); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  CHECK(fs::exists(truth_path));

  REQUIRE(::kill(child.pid(), SIGTERM) == 0);
  CHECK(child.wait_exit(std::chrono::seconds(10)) == 0);
  CHECK(child.read_line(std::chrono::milliseconds(100)).empty());  // READY is the only stdout line
  const std::string err = slurp(dir.path / "err");
  CHECK_THAT(err, Catch::Contains("fault scheduled: at 0.2 s: scanner_gap 3 profiles"));
  CHECK_THAT(err, Catch::Contains("fault scheduled: on sealed #1: slip"));
  CHECK_THAT(err, Catch::Contains("fault: at 0.2 s: scanner_gap 3 profiles (line 2)"));
  CHECK_THAT(err, Catch::Contains("rsi: session started"));
  CHECK_THAT(err, Catch::Contains("SIGTERM received"));

  REQUIRE(fs::exists(truth_path));
  CHECK_FALSE(fs::exists(truth_path.string() + ".tmp"));
  const auto truth = nlohmann::json::parse(slurp(truth_path));
  CHECK(truth["pellets_initial"] == 5);
  CHECK(truth["in_bin"] == 5);
  CHECK(truth["held"].is_null());
  CHECK(truth["tubes"].size() == 6);
  CHECK(truth["lost"].empty());
  CHECK(truth["events"]["inserted"] == 0);
  CHECK(truth["faults_applied"] == 1);  // the slip waits for a seal that never comes
}
