#include <catch2/catch.hpp>

#include "sim_hal/cell_server/sim_args.h"

using namespace pelletcell::sim;

TEST_CASE("pelletcell-sim arguments: the contract's flags and the additions", "[cell_server][args]") {
  const SimArgs a = parse_sim_args({"--config", "c.yaml", "--pellets", "12", "--seed", "7", "--modbus-listen",
                                    "0.0.0.0:1502", "--faults", "f.txt", "--fault", "at 1 slip", "--fault=on sealed 1 leak",
                                    "--truth", "t.json", "--rsi-restart-ms", "250",
                                    "--scanner-listen", "127.0.0.1:0"});
  CHECK(a.config_path == "c.yaml");
  CHECK(a.pellets == 12);
  CHECK(a.seed == 7u);
  REQUIRE(a.modbus_listen);
  CHECK(a.modbus_listen->address == "0.0.0.0");
  CHECK(a.modbus_listen->port == 1502);
  CHECK(a.faults_path == "f.txt");
  CHECK(a.inline_faults == std::vector<std::string>{"at 1 slip", "on sealed 1 leak"});
  CHECK(a.truth_path == "t.json");
  CHECK(a.rsi_restart_ms == 250);
  REQUIRE(a.scanner_listen);
  CHECK(a.scanner_listen->port == 0);

  const SimArgs scene = parse_sim_args({"--config=c.yaml", "--scene", "s.json"});
  CHECK(scene.scene_path == "s.json");
  CHECK_FALSE(scene.pellets);
  CHECK_FALSE(scene.seed);
  CHECK(scene.rsi_restart_ms == 500);
  CHECK(parse_sim_args({"--help"}).help);
}

TEST_CASE("pelletcell-sim arguments: bad ones are refused with the flag named", "[cell_server][args]") {
  using Catch::Contains;
  CHECK_THROWS_WITH(parse_sim_args({}), "--config is required");
  CHECK_THROWS_WITH(parse_sim_args({"--config"}), "--config needs a value");
  CHECK_THROWS_WITH(parse_sim_args({"--config", "c", "--pellets", "many"}), "--pellets: 'many' is not a whole number");
  CHECK_THROWS_WITH(parse_sim_args({"--config", "c", "--pellets", "-3"}), Contains("--pellets"));
  CHECK_THROWS_WITH(parse_sim_args({"--config", "c", "--scene", "s", "--pellets", "3"}),
                    "--scene and --pellets exclude each other");
  CHECK_THROWS_WITH(parse_sim_args({"--config", "c", "--modbus-listen", "1502"}), Contains("is not ADDR:PORT"));
  CHECK_THROWS_WITH(parse_sim_args({"--config", "c", "--modbus-listen", "h:70000"}), Contains("out of range"));
  CHECK_THROWS_WITH(parse_sim_args({"--config", "c", "--rsi-restart-ms", "-1"}), Contains("out of range"));
  CHECK_THROWS_WITH(parse_sim_args({"--config", "c", "--frobnicate"}), "unknown argument '--frobnicate'");
  CHECK_THROWS_WITH(parse_sim_args({"--config", "c", "extra"}), "unknown argument 'extra'");
}
