// The tube-mouth light barriers on the coupler: the cell file's map (parse errors name the key),
// the driver's settings check, and the driver reading them over real TCP (level and the
// interruptions it counts at its polls) against the sim Modbus server.
#include <catch2/catch.hpp>

#include <fstream>
#include <sstream>

#include "core/common/error.h"
#include "core/config/config_loader.h"
#include "tests/gripper_io/rig.h"

using namespace pelletcell;
using namespace pelletcell::gripper;
using pelletcell::test::driver_settings;
using pelletcell::test::wait_until;

namespace {

std::string sim_cell_text() {
  std::ifstream in(PELLETCELL_SOURCE_DIR "/config/sim-cell.yaml");
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// The sim cell file with its tube_mouth list replaced.
std::string with_tube_mouth(const std::string& list) {
  std::string text = sim_cell_text();
  const std::string key = "tube_mouth: [4, 5, 6, 7, 8, 9]";
  const std::size_t at = text.find(key);
  REQUIRE(at != std::string::npos);
  return text.replace(at, key.size(), "tube_mouth: " + list);
}

std::string config_error(const std::string& text) {
  try {
    parse_cell_config(text, "cell.yaml");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

GripperIoSettings mouth_settings(std::uint16_t port, std::vector<int> inputs) {
  GripperIoSettings s = driver_settings(port);
  s.map.input_tube_mouth = std::move(inputs);
  return s;
}

}  // namespace

TEST_CASE("the cell file maps one tube-mouth input per tube, or none") {
  const CellConfig config = parse_cell_config(sim_cell_text(), "cell.yaml");
  CHECK(config.gripper.input_tube_mouth == std::vector<int>{4, 5, 6, 7, 8, 9});
  CHECK(config.gripper.input_tube_mouth.size() == config.tubes.mouths_base_mm.size());
  CHECK(parse_cell_config(with_tube_mouth("[]"), "cell.yaml").gripper.input_tube_mouth.empty());

  CHECK_THAT(config_error(with_tube_mouth("[4, 5, 6]")),
             Catch::Contains("gripper.discrete_inputs.tube_mouth") && Catch::Contains("3 inputs for 6 tubes"));
  CHECK_THAT(config_error(with_tube_mouth("[4, 5, 6, 7, 8, x]")),
             Catch::Contains("gripper.discrete_inputs.tube_mouth") && Catch::Contains("item 5 'x'"));
  CHECK_THAT(config_error(with_tube_mouth("[4, 5, 6, 7, 8, 70000]")), Catch::Contains("not a Modbus address"));
  CHECK_THAT(config_error(with_tube_mouth("[4, 5, 6, 7, 8, 1]")),
             Catch::Contains("tube_mouth[5]") && Catch::Contains("already used by gripper.discrete_inputs.part_present"));
  CHECK_THAT(config_error(with_tube_mouth("[4, 5, 6, 7, 8, 4]")), Catch::Contains("already used"));
  CHECK_THAT(config_error(with_tube_mouth("4")), Catch::Contains("tube_mouth") && Catch::Contains("expected a list"));
}

TEST_CASE("the driver refuses a tube-mouth map it cannot read") {
  auto io = make_modbus_gripper_io();
  CHECK_THROWS_WITH(io->configure(mouth_settings(1502, {4, -1})), Catch::Contains("tube_mouth[1]"));
  CHECK_THROWS_WITH(io->configure(mouth_settings(1502, {4, 4})), Catch::Contains("both tube_mouth[0] and tube_mouth[1]"));
  CHECK_THROWS_WITH(io->configure(mouth_settings(1502, {4, 3000})), Catch::Contains("more than one Modbus read"));
  CHECK_NOTHROW(io->configure(mouth_settings(1502, {9, 4, 6})));
}

TEST_CASE("the driver reads the tube-mouth beams and counts each interruption") {
  sim::ModbusServerSettings server_settings;
  server_settings.map.input_tube_mouth = {4, 5, 6};
  sim::ModbusGripperServer server(server_settings);
  server.start();
  auto io = make_modbus_gripper_io();
  io->configure(mouth_settings(server.port(), {4, 5, 6}));
  io->activate();
  REQUIRE(wait_until([&] { return io->status().inputs_valid; }));
  GripperStatus s = io->status();
  REQUIRE(s.mouth_interrupted.size() == 3);
  REQUIRE(s.mouth_passes.size() == 3);
  CHECK(s.mouth_interrupted == std::vector<bool>{false, false, false});
  CHECK(s.mouth_passes == std::vector<std::uint64_t>{0, 0, 0});

  const auto polls_after = [&](std::uint64_t polls) {
    return wait_until([&] { return io->status().polls >= polls + 2; });
  };
  server.set_discrete_input(5, true);  // a pellet in tube 1's beam
  REQUIRE(wait_until([&]() -> bool { return io->status().mouth_interrupted[1]; }));
  s = io->status();
  CHECK(s.mouth_passes == std::vector<std::uint64_t>{0, 1, 0});
  REQUIRE(polls_after(s.polls));
  CHECK(io->status().mouth_passes[1] == 1);  // a level held over several polls is one pass

  server.set_discrete_input(5, false);
  REQUIRE(wait_until([&]() -> bool { return !io->status().mouth_interrupted[1]; }));
  server.set_discrete_input(5, true);
  REQUIRE(wait_until([&] { return io->status().mouth_passes[1] == 2; }));
  server.set_discrete_input(5, false);
  server.set_discrete_input(6, true);  // tube 2 blocked (a jam keeps it so)
  REQUIRE(wait_until([&]() -> bool { return io->status().mouth_interrupted[2]; }));
  s = io->status();
  CHECK(s.mouth_interrupted == std::vector<bool>{false, false, true});
  CHECK(s.mouth_passes == std::vector<std::uint64_t>{0, 2, 1});
  // A command's fresh poll carries the beams too.
  const GripperResult r = io->execute(GripperCommand::refresh, std::chrono::milliseconds(2000));
  REQUIRE(r.ok);
  CHECK(r.status.mouth_interrupted[2]);
  io->deactivate();
}

TEST_CASE("tube-mouth inputs the device does not have fault the link, naming them") {
  sim::ModbusGripperServer server{sim::ModbusServerSettings{}};  // 16 discrete inputs
  server.start();
  auto io = make_modbus_gripper_io();
  io->configure(mouth_settings(server.port(), {300, 301}));
  io->activate();
  REQUIRE(wait_until([&] { return io->status().state == GripperLinkState::faulted; }));
  CHECK_THAT(io->status().last_error, Catch::Contains("discrete inputs 300..301 (tube_mouth)") &&
                                          Catch::Contains("illegal data address"));
  io->deactivate();
}
