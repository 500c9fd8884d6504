// The demo's config copy: the same cell with the ports and directories replaced, as valid as the
// original; free ports distinct.
#include <catch2/catch.hpp>
#include <fstream>
#include <sstream>

#include "core/common/error.h"
#include "core/config/config_loader.h"
#include "tools/pelletctl/demo_config.h"

using namespace pelletcell;
using namespace pelletcell::cli;

namespace {
std::string default_cell_text() {
  std::ifstream in(std::string(PELLETCELL_SOURCE_DIR) + "/config/sim-cell.yaml");
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}
}  // namespace

TEST_CASE("demo config: ports and run directories replaced, everything else kept") {
  const std::string original_text = default_cell_text();
  const CellConfig original = parse_cell_config(original_text, "sim-cell.yaml");
  const DemoPorts ports{40001, 40002, 40003};
  const std::string text = demo_config_text(original_text, ports, {"/tmp/run/state", "/tmp/run/d.sock", "staff"},
                                            "sim-cell.yaml");
  const CellConfig copy = parse_cell_config(text, "copy");
  CHECK(copy.robot.rsi_port == 40001);
  CHECK(copy.gripper.port == 40002);
  CHECK(copy.scanner.port == 40003);
  CHECK(copy.daemon.state_dir == "/tmp/run/state");
  CHECK(copy.daemon.socket_path == "/tmp/run/d.sock");
  CHECK(copy.daemon.socket_group == "staff");
  CHECK(copy.bin.x_max_mm == original.bin.x_max_mm);
  CHECK(copy.tubes.mouths_base_mm.size() == original.tubes.mouths_base_mm.size());
  CHECK(copy.gripper.T_flange_tcp.z_mm == original.gripper.T_flange_tcp.z_mm);
  CHECK(copy.picking.max_attempts == original.picking.max_attempts);
}

TEST_CASE("demo config: text that is not a cell description is a ConfigError") {
  CHECK_THROWS_AS(demo_config_text("[1, 2", {}, {}, "broken.yaml"), ConfigError);
  CHECK_THROWS_AS(demo_config_text("- a\n- b\n", {}, {}, "list.yaml"), ConfigError);
  CHECK_THROWS_WITH(demo_config_text("robot: {rsi_port: 1}\n", {}, {}, "partial.yaml"), Catch::Contains("gripper"));
}

TEST_CASE("demo config: three distinct free ports") {
  const DemoPorts ports = pick_free_ports();
  CHECK(ports.rsi != 0);
  CHECK(ports.modbus != ports.scanner);
  CHECK(ports.modbus != 0);
  CHECK(ports.scanner != 0);
}
