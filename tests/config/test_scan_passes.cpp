// picking.scan_passes: the sweeps one scan merges; read strictly (a list of distinct passes 0..2).
#include "tests/config/sim_cell_text.h"

using namespace pelletcell;
using namespace pelletcell::test;

namespace {
const std::string kShipped = "scan_passes: [0, 2]";
}

TEST_CASE("scan_passes: the shipped cell merges straight down and tilted -15; a list of passes is read in order", "[config][picking]") {
  const std::string base = sim_cell_text();
  CHECK(parse_cell_config(base, "cell.yaml").picking.scan_passes == std::vector<int>{0, 2});
  CHECK(parse_cell_config(replaced(base, kShipped, "scan_passes: [2, 0]"), "cell.yaml").picking.scan_passes ==
        std::vector<int>{2, 0});
  CHECK(parse_cell_config(replaced(base, kShipped, "scan_passes:\n    - 1\n    - 2"), "cell.yaml").picking.scan_passes ==
        std::vector<int>{1, 2});
}

TEST_CASE("scan_passes: bad lists name file, line, key and the item", "[config][picking]") {
  const std::string base = sim_cell_text();
  const int line = line_of(base, kShipped);
  const std::string at = at_line("cell.yaml", line) + "picking.scan_passes: ";
  CHECK(config_error(replaced(base, kShipped, "scan_passes: []")) ==
        at + "at least one pass is needed (0 straight down, 1 and 2 tilted)");
  CHECK(config_error(replaced(base, kShipped, "scan_passes: [0, 3]")) == at + "item 1 '3' is not a pass 0..2");
  CHECK(config_error(replaced(base, kShipped, "scan_passes: [-1]")) == at + "item 0 '-1' is not a pass 0..2");
  CHECK(config_error(replaced(base, kShipped, "scan_passes: [1.5]")) == at + "item 0 '1.5' is not a pass 0..2");
  CHECK(config_error(replaced(base, kShipped, "scan_passes: [2, 2]")) == at + "pass 2 is listed twice");
  CHECK(config_error(replaced(base, kShipped, "scan_passes: [0, 1, 2, 0, 1]")).find("at most 4") != std::string::npos);
  CHECK(config_error(replaced(base, kShipped, "scan_passes: 0")).find("expected a list") != std::string::npos);
  CHECK(config_error(replaced(base, kShipped, "scan_passes: [[0]]")).find("item 0") != std::string::npos);
  // Missing: every picking key is required.
  CHECK(config_error(replaced(base, "  " + kShipped, "")).find("missing key 'scan_passes'") != std::string::npos);
}
