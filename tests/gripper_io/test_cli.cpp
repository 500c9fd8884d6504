// The pelletctl gripper contract, checked by running the built pelletctl against the sim Modbus
// server: JSON keys and values, the coils each action sets, exit codes for failures; and the
// standalone pelletcell-sim-modbus as a process.
#include <signal.h>
#include <sys/wait.h>

#include <catch2/catch.hpp>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "core/config/config_loader.h"
#include "sim_hal/modbus/modbus_server.h"
#include "tests/gripper_io/rig.h"
#include "tests/support/command_run.h"

using namespace pelletcell;
namespace fs = std::filesystem;

namespace {

const std::string kPelletctl = PELLETCELL_BINARY_DIR "/tools/pelletctl/pelletctl";
const std::string kConfig = PELLETCELL_SOURCE_DIR "/config/sim-cell.yaml";

using test_support::Run;
using test_support::slurp;

Run pelletctl(const std::string& arguments) {
  const fs::path dir = fs::temp_directory_path() / ("gripper-cli-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string command = kPelletctl + " gripper " + arguments + " > " + (dir / "out").string() +
                              " 2> " + (dir / "err").string();
  const int status = std::system(command.c_str());
  Run run{WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(dir / "out"), slurp(dir / "err")};
  fs::remove_all(dir);
  return run;
}

std::string endpoint(std::uint16_t port) { return "--modbus 127.0.0.1:" + std::to_string(port); }

struct Device {
  Device() : map(load_cell_config(kConfig).gripper), server(settings_for(map)) { server.start(); }
  static sim::ModbusServerSettings settings_for(const GripperIoMap& map) {
    sim::ModbusServerSettings s;
    s.map = map;
    s.unit_id = map.unit_id;
    return s;
  }
  std::string args(const std::string& action) const {
    return endpoint(server.port()) + " --config " + kConfig + " " + action + " --json";
  }
  GripperIoMap map;
  sim::ModbusGripperServer server;
};

nlohmann::json parse_status(const Run& run) {
  INFO("stdout: " << run.out << "stderr: " << run.err);
  REQUIRE(run.exit_code == 0);
  const auto json = nlohmann::json::parse(run.out);  // one object, nothing else on stdout
  REQUIRE(json.is_object());
  for (const char* key : {"connected", "vacuum_ok", "part_present"}) {
    REQUIRE(json.contains(key));
    CHECK(json[key].is_boolean());
  }
  REQUIRE(json.contains("vacuum_mbar"));
  CHECK(json["vacuum_mbar"].is_number());
  return json;
}

}  // namespace

TEST_CASE("pelletctl gripper status prints the device's inputs as one JSON object") {
  REQUIRE(fs::exists(kPelletctl));
  Device device;
  auto json = parse_status(pelletctl(device.args("status")));
  CHECK(json["connected"] == true);
  CHECK(json["vacuum_ok"] == false);
  CHECK(json["part_present"] == false);
  CHECK(json["vacuum_mbar"] == 0.0);
  CHECK(device.server.coil_changes().empty());  // status writes nothing

  sim::ModbusServerSettings manual = Device::settings_for(device.map);
  manual.world = false;
  sim::ModbusGripperServer scripted(manual);
  scripted.start();
  scripted.set_input_register(device.map.register_vacuum_mbar, 712);
  scripted.set_discrete_input(device.map.input_vacuum_ok, true);
  scripted.set_discrete_input(device.map.input_part_present, true);
  json = parse_status(pelletctl(endpoint(scripted.port()) + " --config " + kConfig + " status --json"));
  CHECK(json["vacuum_mbar"] == 712.0);
  CHECK(json["vacuum_ok"] == true);
  CHECK(json["part_present"] == true);
}

TEST_CASE("pelletctl gripper vacuum-on, vacuum-off and blow drive the coils") {
  Device device;
  device.server.set_sealed(true);
  auto json = parse_status(pelletctl(device.args("vacuum-on")));
  CHECK(json["connected"] == true);
  CHECK(device.server.coil(device.map.coil_vacuum_on));
  // The vacuum builds on the device after the command; a later status sees it.
  REQUIRE(test::wait_until([&] { return device.server.discrete_input(device.map.input_part_present); }));
  json = parse_status(pelletctl(device.args("status")));
  CHECK(json["vacuum_ok"] == true);
  CHECK(json["part_present"] == true);
  CHECK(json["vacuum_mbar"].get<double>() >= device.map.vacuum_ok_mbar);

  parse_status(pelletctl(device.args("vacuum-off")));
  CHECK_FALSE(device.server.coil(device.map.coil_vacuum_on));

  parse_status(pelletctl(device.args("blow")));
  const auto changes = device.server.coil_changes();
  REQUIRE(changes.size() >= 2);
  CHECK(changes[changes.size() - 2].address == device.map.coil_blow_off);
  CHECK(changes[changes.size() - 2].value == true);
  CHECK(changes.back().address == device.map.coil_blow_off);
  CHECK(changes.back().value == false);
}

TEST_CASE("pelletctl gripper: unreachable or silent device fails with the cause on stderr") {
  SECTION("nothing listening") {
    const auto port = test::closed_port();
    const Run run = pelletctl(endpoint(port) + " --config " + kConfig + " status --json");
    CHECK(run.exit_code == 1);
    CHECK(run.out.empty());
    CHECK_THAT(run.err, Catch::Contains("127.0.0.1:" + std::to_string(port)) && Catch::Contains("refused"));
  }
  SECTION("accepts, never answers: gives up after the configured timeout") {
    test::SilentListener silent;
    const Run run = pelletctl(endpoint(silent.port()) + " --config " + kConfig + " vacuum-on --json");
    CHECK(run.exit_code == 1);
    CHECK(run.out.empty());
    CHECK_THAT(run.err, Catch::Contains("no answer within 500 ms"));
  }
  SECTION("wrong unit id") {
    sim::ModbusServerSettings other;
    other.unit_id = 9;
    sim::ModbusGripperServer server(other);
    server.start();
    const Run run = pelletctl(endpoint(server.port()) + " --config " + kConfig + " status --json");
    CHECK(run.exit_code == 1);
    CHECK_THAT(run.err, Catch::Contains("unit 1") && Catch::Contains("exception 11"));
  }
}

TEST_CASE("pelletctl gripper: bad arguments exit 2, a bad config exits 3") {
  Device device;
  CHECK(pelletctl(endpoint(device.server.port()) + " --json").exit_code == 2);
  CHECK(pelletctl(endpoint(device.server.port()) + " suck --json").exit_code == 2);
  CHECK(pelletctl(endpoint(device.server.port()) + " status status").exit_code == 2);
  CHECK(pelletctl("--modbus 127.0.0.1 status --json").exit_code == 2);
  CHECK(pelletctl("--modbus 127.0.0.1:70000 status --json").exit_code == 2);
  CHECK(pelletctl("--modbus 127.0.0.1:1502 --frobnicate status").exit_code == 2);
  const Run missing = pelletctl(endpoint(device.server.port()) + " --config /nonexistent/cell.yaml status");
  CHECK(missing.exit_code == 3);
  CHECK_THAT(missing.err, Catch::Contains("/nonexistent/cell.yaml"));
  CHECK(device.server.requests() == 0);
}

TEST_CASE("pelletcell-sim-modbus serves the config's map until SIGTERM") {
  const std::string server = PELLETCELL_BINARY_DIR "/sim_hal/modbus/pelletcell-sim-modbus";
  REQUIRE(fs::exists(server));
  // The shell prints its pid, then becomes the server (exec), so the pid is the server's.
  const std::string command = "sh -c 'echo $$; exec " + server + " --config " + kConfig + " --port 0 --sealed'";
  FILE* pipe = ::popen(command.c_str(), "r");
  REQUIRE(pipe != nullptr);
  char line[256] = {};
  REQUIRE(std::fgets(line, sizeof line, pipe) != nullptr);
  const pid_t pid = static_cast<pid_t>(std::stol(line));
  REQUIRE(std::fgets(line, sizeof line, pipe) != nullptr);
  const std::string listening = line;
  REQUIRE_THAT(listening, Catch::StartsWith("listening on 127.0.0.1:"));
  const std::string port = listening.substr(listening.rfind(':') + 1, listening.find('\n') - listening.rfind(':') - 1);

  const std::string args = "--modbus 127.0.0.1:" + port + " --config " + kConfig;
  parse_status(pelletctl(args + " vacuum-on --json"));
  nlohmann::json json;
  // The cup is sealed, so the vacuum builds and the part is seen.
  REQUIRE(test::wait_until([&] {
    json = parse_status(pelletctl(args + " status --json"));
    return json["part_present"] == true;
  }, std::chrono::milliseconds(10000)));
  CHECK(json["vacuum_ok"] == true);

  REQUIRE(::kill(pid, SIGTERM) == 0);
  const int status = ::pclose(pipe);
  CHECK(WIFEXITED(status));
  CHECK(WEXITSTATUS(status) == 0);
  CHECK(pelletctl(args + " status --json").exit_code == 1);  // gone
}

TEST_CASE("pelletcell-sim-modbus refuses bad arguments") {
  const std::string server = PELLETCELL_BINARY_DIR "/sim_hal/modbus/pelletcell-sim-modbus";
  CHECK(WEXITSTATUS(std::system((server + " --port 70000 2>/dev/null").c_str())) == 2);
  CHECK(WEXITSTATUS(std::system((server + " --unit-id x 2>/dev/null").c_str())) == 2);
  CHECK(WEXITSTATUS(std::system((server + " --config /nonexistent.yaml 2>/dev/null").c_str())) == 3);
}
