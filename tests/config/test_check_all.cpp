// check_cell_config_text / _file: every problem of a file at once (pelletctl check-config). Each
// message must be exactly what the loader raises for that problem alone, and the first one what
// the loader raises for the whole file.
#include <filesystem>
#include <fstream>
#include <random>

#include "tests/config/sim_cell_text.h"

using namespace pelletcell;
using namespace pelletcell::test;
using Catch::Matchers::Contains;

namespace {

struct Edit {
  std::string from, to;
};

std::string edited(std::string text, const std::vector<Edit>& edits) {
  for (const Edit& edit : edits) text = replaced(text, edit.from, edit.to);
  return text;
}

// Each edit alone, through the loader: the expected messages, in the order given.
std::vector<std::string> one_by_one(const std::string& base, const std::vector<Edit>& edits) {
  std::vector<std::string> out;
  for (const Edit& edit : edits) out.push_back(config_error(replaced(base, edit.from, edit.to)));
  return out;
}

}  // namespace

TEST_CASE("a valid file has no errors and gives the config", "[config][check]") {
  const CellConfigCheck check = check_cell_config_file(sim_cell_path());
  CHECK(check.errors.empty());
  REQUIRE(check.config);
  CHECK(check.config->scanner.llt.registers.heartbeat_timeout == 0x938u);
  CHECK(check.config->source_path == sim_cell_path());
}

TEST_CASE("errors in many sections and keys are all reported, in file order", "[config][check]") {
  const std::string base = sim_cell_text();
  // In file order; two in the scanner section (one nested in llt), two in one gripper map.
  const std::vector<Edit> edits = {
      {"diameter: 12.0", "diameter: 0"},
      {"exposure_us: 500", "exposure_us: -1"},
      {"trigger_value: -1", "trigger_value: -2"},
      {"fields: [x, z]", "fields: [x, q]"},
      {"rsi_port: 49152", "rsi_port: 70000"},
      {"open: 2, ", "open: two, "},
      {"close: 3}", "clse: 3}"},
      {"exposure_us: 2000", "exposure_us: \"2000\""},
      {"log_level: info ", "log_level: loud "},
  };
  const CellConfigCheck check = check_cell_config_text(edited(base, edits), "cell.yaml");
  CHECK_FALSE(check.config);
  const std::vector<std::string> alone = one_by_one(base, edits);
  // A map's keys are checked when it is read, before its values: clse first, then open's value,
  // then the key clse replaced is missing (at the map's line).
  const std::string missing_close = at_line("cell.yaml", line_of(base, "coils: {")) + "gripper.coils: missing key 'close'";
  const std::vector<std::string> expected = {alone[0], alone[1], alone[2], alone[3], alone[4], alone[6],
                                             alone[5], missing_close, alone[7], alone[8]};
  CHECK_THAT(alone[6], Contains("gripper.coils.clse: unknown key (did you mean 'close'?)"));
  CHECK(check.errors == expected);
}

TEST_CASE("a section that cannot be read is one error; the others are still read", "[config][check]") {
  const std::string base = sim_cell_text();
  std::string text = replaced(base, "T_flange_sensor: {x: 0, y: 0, z: 60, a: 90, b: 0, c: 0}", "T_flange_sensor: 60");
  text = replaced(text, "scan_passes: [0, 2]", "scan_passes: [0, 3]");
  text = replaced(text, "standing_max_tilt: 15", "standing_max_tilt: -15");
  const CellConfigCheck check = check_cell_config_text(text, "cell.yaml");
  REQUIRE(check.errors.size() == 3);
  CHECK_THAT(check.errors[0], Contains("scanner.T_flange_sensor: expected a map of keys, got '60'"));
  CHECK_THAT(check.errors[1], Contains("classification.standing_max_tilt: -15 is out of range [0, 90]"));
  CHECK_THAT(check.errors[2], Contains("picking.scan_passes: item 1 '3' is not a pass 0..2"));
}

TEST_CASE("cross-field checks run only on a file whose keys read cleanly", "[config][check]") {
  const std::string base = sim_cell_text();
  // Alone, a cross-field problem is reported as the loader reports it.
  const std::string narrow = replaced(base, "inner_diameter: 12.6", "inner_diameter: 11.9");
  CHECK(check_cell_config_text(narrow, "cell.yaml").errors == std::vector<std::string>{config_error(narrow)});
  // A key error elsewhere: its stand-in value must not raise cross-field errors of its own (the
  // stand-in for x_min would be -10000, outside the workspace), and the real one waits for a
  // clean read.
  const std::string both = replaced(narrow, "x_min: 440", "x_min: west");
  const CellConfigCheck check = check_cell_config_text(both, "cell.yaml");
  REQUIRE(check.errors.size() == 1);
  CHECK_THAT(check.errors[0], Contains("bin.x_min: expected a number, got 'west'"));
}

TEST_CASE("a file that is not a cell at all is one error", "[config][check]") {
  const auto errors = [](const std::string& text) { return check_cell_config_text(text, "cell.yaml").errors; };
  CHECK(errors("") == std::vector<std::string>{config_error("")});
  CHECK(errors("pellet: [1, 2\n") == std::vector<std::string>{config_error("pellet: [1, 2\n")});
  CHECK(errors("- a\n- b\n") == std::vector<std::string>{config_error("- a\n- b\n")});
  CHECK(errors("a: 1\n---\nb: 2\n") == std::vector<std::string>{config_error("a: 1\n---\nb: 2\n")});
  const auto missing = check_cell_config_file("/nonexistent/cell.yaml");
  CHECK(missing.errors == std::vector<std::string>{"/nonexistent/cell.yaml: cannot read cell config: no such file"});
  CHECK_FALSE(missing.config);
}

TEST_CASE("a file of only section names reports each missing section once", "[config][check]") {
  const CellConfigCheck check = check_cell_config_text("pellet: {diameter: 12, length: 16}\n", "cell.yaml");
  const std::vector<std::string> sections = {"bin", "tubes", "scanner", "robot", "gripper", "camera",
                                             "classification", "picking", "daemon"};
  REQUIRE(check.errors.size() == sections.size());
  for (std::size_t i = 0; i < sections.size(); ++i) CHECK(check.errors[i] == "cell.yaml:1: missing key '" + sections[i] + "'");
}

TEST_CASE("on mutated files the first error is the loader's and no error means it loads", "[config][check][fuzz]") {
  const std::string base = sim_cell_text();
  std::mt19937 random(20261213);
  int refused = 0;
  for (int i = 0; i < 400; ++i) {
    std::string text = base;
    // Up to three edits: a byte replaced or a run erased, anywhere.
    for (int k = 0, n = 1 + static_cast<int>(random() % 3); k < n && !text.empty(); ++k) {
      const std::size_t at = random() % text.size();
      if (random() % 2 == 0) {
        text[at] = ":{}[]-#'\" ,x0123456789."[random() % 24];
      } else {
        text.erase(at, 1 + random() % 20);
      }
    }
    INFO("variant " << i);
    std::optional<std::string> loader_error;
    try {
      parse_cell_config(text, "fuzz.yaml");
    } catch (const ConfigError& error) {
      loader_error = error.what();
    }
    CellConfigCheck check;
    CHECK_NOTHROW(check = check_cell_config_text(text, "fuzz.yaml"));
    CHECK(check.config.has_value() == !loader_error);
    if (loader_error) {
      ++refused;
      REQUIRE_FALSE(check.errors.empty());
      CHECK(check.errors.front() == *loader_error);
    } else {
      CHECK(check.errors.empty());
    }
  }
  CHECK(refused > 100);
}
