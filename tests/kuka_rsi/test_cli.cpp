// The command-line contract of `pelletctl rsi-move` and `pelletctl rsi-config`, checked by
// running the built pelletctl as a process: rsi-move against the simulated robot (JSON keys, the
// TCP at the target, exit codes and the cause on stderr), rsi-config's files read back.
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <future>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/config/config_loader.h"
#include "core/motion/correction.h"
#include "hal/kuka_rsi/rsi_controller_config.h"
#include "tests/kuka_rsi/rsi_test_support.h"
#include "tests/support/command_run.h"

using namespace rsi_test;
namespace fs = std::filesystem;

namespace {

const std::string kPelletctl = PELLETCELL_BINARY_DIR "/tools/pelletctl/pelletctl";

using test_support::Run;
using test_support::slurp;

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("rsi-cli-" + std::to_string(::getpid()) + "-" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

Run pelletctl(const std::string& arguments, const std::string& name, const std::string& environment = "") {
  const fs::path dir = scratch(name);
  const std::string command =
      environment + " " + kPelletctl + " " + arguments + " > " + (dir / "out").string() + " 2> " + (dir / "err").string();
  const int status = std::system(command.c_str());
  Run run{WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(dir / "out"), slurp(dir / "err")};
  fs::remove_all(dir);
  return run;
}

std::uint16_t free_udp_port() {
  const int fd = socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof(address));
  socklen_t length = sizeof(address);
  getsockname(fd, reinterpret_cast<sockaddr*>(&address), &length);
  close(fd);
  return ntohs(address.sin_port);
}

// True once someone else holds the port (our probe, without SO_REUSEADDR, cannot bind it).
bool port_taken(std::uint16_t port) {
  const int fd = socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(port);
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  const bool taken = bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof(address)) != 0;
  close(fd);
  return taken;
}

// rsi-move in the background; the simulated robot starts once it listens, and runs until stopped.
struct MoveRun {
  MoveRun(const std::string& move_arguments, const std::string& name) : port(free_udp_port()) {
    const std::string arguments = "rsi-move --listen 127.0.0.1:" + std::to_string(port) + " " + move_arguments;
    result = std::async(std::launch::async, [arguments, name] { return pelletctl(arguments, name); });
    listening = wait_until([&] { return port_taken(port); }, 20.0);
    if (listening) {
      // The port is bound in configure(); the driver answers only once activate() has locked
      // the process's memory, which took up to ~5 s on this VM under load (pelletctl maps a lot).
      // A KR C4 program is started once the sensor side is up; this robot starts at the bind,
      // so its Timeout must outlast that start-up or it ends the session before the first reply.
      auto config = robot_config(port);
      config.timeout_cycles = 5000;
      robot = std::make_unique<SimRobot>(config);
      robot->start();
    }
  }
  std::uint16_t port;
  std::future<Run> result;
  bool listening = false;
  std::unique_ptr<SimRobot> robot;
};

}  // namespace

TEST_CASE("rsi-move moves the simulated robot by the offset and prints the contract JSON") {
  if (!fs::exists(kPelletctl)) FAIL("pelletctl is not built: " << kPelletctl);
  MoveRun move("--by 10,20,-5,0,0,5 --speed 100 --timeout 30 --json", "move");
  REQUIRE(move.listening);
  const Run run = move.result.get();
  INFO("stdout: " << run.out << "\nstderr: " << run.err);
  REQUIRE(run.exit_code == 0);
  const auto json = nlohmann::json::parse(run.out);  // one object, nothing else on stdout
  for (const char* key : {"cycles", "late_replies", "max_delay", "final_error_mm"}) {
    REQUIRE(json.contains(key));
    CHECK(json[key].is_number());
  }
  for (const char* key : {"p50", "p99", "p999", "max"}) CHECK(json["reply_latency_us"][key].is_number());
  CHECK(json["cycles"].get<double>() > 250);  // the move plus the one-second hold
  CHECK(json["final_error_mm"].get<double>() <= 0.05);
  // Truth from the robot's side: it was asked to stop (Stop = 1) with its TCP at the target.
  REQUIRE(wait_until([&] { return !move.robot->running(); }, 5.0));
  CHECK(move.robot->counters().stop_reason == SimStopReason::stop_requested);
  const auto T_target = apply_correction(to_isometry(SimRobotConfig{}.start_pose), KukaFrame{10, 20, -5, 0, 0, 5});
  CHECK(translation_distance_mm(to_isometry(move.robot->tcp_pose()), T_target) <= 0.05);
  CHECK(rotation_distance_deg(to_isometry(move.robot->tcp_pose()), T_target) <= 0.01);
}

TEST_CASE("rsi-move refuses a target outside the workspace: exit 1, the cause on stderr, nothing moved") {
  if (!fs::exists(kPelletctl)) FAIL("pelletctl is not built: " << kPelletctl);
  MoveRun move("--by 0,0,250 --json", "refuse");  // sim-cell workspace z <= 700, start z 500
  REQUIRE(move.listening);
  const Run run = move.result.get();
  CHECK(run.exit_code == 1);
  CHECK(run.out.empty());
  CHECK_THAT(run.err, Catch::Contains("workspace"));
  for (const auto& r : move.robot->record()) CHECK(r.correction == Six{});
}

TEST_CASE("rsi-move and rsi-config refuse bad arguments with the usage exit code") {
  if (!fs::exists(kPelletctl)) FAIL("pelletctl is not built: " << kPelletctl);
  CHECK(pelletctl("rsi-move --listen 127.0.0.1:49999 --json", "no-by").exit_code == 2);
  CHECK(pelletctl("rsi-move --listen 127.0.0.1:49999 --by 1,2 --json", "short-by").exit_code == 2);
  CHECK(pelletctl("rsi-move --listen 127.0.0.1 --by 1,2,3 --json", "no-port").exit_code == 2);
  CHECK(pelletctl("rsi-move --listen 127.0.0.1:49999 --by 1,2,3 --speed -4 --json", "speed").exit_code == 2);
  CHECK(pelletctl("rsi-config --sentype ImFree --ip 127.0.0.1 --port 49152 --cycle 7 -o /tmp/x", "cycle").exit_code == 2);
  CHECK(pelletctl("rsi-config --ip 127.0.0.1 --port 49152 -o /tmp/x", "sentype").exit_code == 2);
}

TEST_CASE("rsi-config writes an ETHERNET config and a KRL program that agree with the driver") {
  if (!fs::exists(kPelletctl)) FAIL("pelletctl is not built: " << kPelletctl);
  const fs::path dir = scratch("config");
  const Run run = pelletctl("rsi-config --sentype ImFree --ip 192.168.1.20 --port 49152 --cycle 4 -o " + dir.string(),
                            "config-run");
  INFO("stderr: " << run.err);
  REQUIRE(run.exit_code == 0);
  CHECK_THAT(run.out, Catch::Contains("pelletcell_rsi.xml") && Catch::Contains("pelletcell_rsi.src"));
  const auto config = parse_ethernet_config(slurp(dir / "pelletcell_rsi.xml"));
  CHECK(config.ip_number == "192.168.1.20");
  CHECK(config.port == "49152");
  CHECK(config.sentype == "ImFree");
  // Every RECEIVE tag is something the driver writes, with HOLDON="1" on the corrections.
  const auto names = settings_from(load_cell_config(default_config_path()).robot).names;
  bool saw_correction = false;
  for (const auto& e : config.receive) {
    if (e.tag.rfind(names.cart_correction + ".", 0) == 0) {
      saw_correction = true;
      CHECK(e.holdon == 1);
    }
  }
  CHECK(saw_correction);
  CHECK_THAT(slurp(dir / "pelletcell_rsi.src"), Catch::Contains("#IPO_FAST"));
  fs::remove_all(dir);
}

TEST_CASE("rsi-config writes the element names of the cell config") {
  if (!fs::exists(kPelletctl)) FAIL("pelletctl is not built: " << kPelletctl);
  const fs::path dir = scratch("names");
  std::string cell = slurp(PELLETCELL_SOURCE_DIR "/config/sim-cell.yaml");
  for (const auto& [from, to] : {std::pair<std::string, std::string>{"cart_correction: RKorr", "cart_correction: Korr"},
                                 {"digital_inputs: []", "digital_inputs: [DiL]"}}) {
    const auto at = cell.find(from);
    REQUIRE(at != std::string::npos);
    cell.replace(at, from.size(), to);
  }
  std::ofstream(dir / "cell.yaml") << cell;
  const Run run = pelletctl("rsi-config --sentype ImFree --ip 127.0.0.1 --port 49152 -o " + (dir / "out").string(),
                            "names-run", "PELLETCELL_CONFIG=" + (dir / "cell.yaml").string());
  INFO("stderr: " << run.err);
  REQUIRE(run.exit_code == 0);
  const auto config = parse_ethernet_config(slurp(dir / "out" / "pelletcell_rsi.xml"));
  bool korr = false, rkorr = false, dil = false;
  for (const auto& e : config.receive) {
    korr = korr || e.tag == "Korr.X";
    rkorr = rkorr || e.tag.rfind("RKorr", 0) == 0;
  }
  for (const auto& e : config.send) dil = dil || e.tag == "DiL";
  CHECK(korr);
  CHECK_FALSE(rkorr);
  CHECK(dil);
  fs::remove_all(dir);
}
