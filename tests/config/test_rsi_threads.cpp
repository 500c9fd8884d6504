// robot.rsi_cpu, rsi_standby_cpu, rsi_spin_us, rsi_standby_after_us: read from the file, bounds
// that follow the cycle, the standby's CPU against the RSI thread's. Each edit rewrites the
// value on the key's own line, whatever sim-cell.yaml ships, so the shipped values may change.
#include "tests/config/sim_cell_text.h"

using namespace pelletcell;
using namespace pelletcell::test;

namespace {

int line_of_key(const std::string& text, const std::string& key) { return line_of(text, "\n  " + key + ": ") + 1; }

}  // namespace

TEST_CASE("the RSI thread keys are read as written", "[config][rsi]") {
  std::string text = sim_cell_text();
  text = with_value(text, "rsi_standby_reply", "true");
  text = with_value(text, "rsi_cpu", "1");
  text = with_value(text, "rsi_standby_cpu", "0");
  text = with_value(text, "rsi_spin_us", "200");
  text = with_value(text, "rsi_standby_after_us", "1500");
  const RobotSpec robot = parse_cell_config(text, "cell.yaml").robot;
  CHECK(robot.rsi_standby_reply);
  CHECK(robot.rsi_cpu == 1);
  CHECK(robot.rsi_standby_cpu == 0);
  CHECK(robot.rsi_spin_us == 200);
  CHECK(robot.rsi_standby_after_us == 1500);

  const RobotSpec off =
      parse_cell_config(with_value(with_value(text, "rsi_cpu", "-1"), "rsi_standby_cpu", "-1"), "cell.yaml").robot;
  CHECK(off.rsi_cpu == -1);
  CHECK(off.rsi_standby_cpu == -1);
}

TEST_CASE("CPUs outside -1..1023 are refused at their line", "[config][rsi]") {
  const std::string base = sim_cell_text();
  for (const std::string key : {"rsi_cpu", "rsi_standby_cpu"}) {
    for (const std::string value : {"1024", "-2"}) {
      const std::string text = with_value(base, key, value);
      CHECK(config_error(text) == at_line("cell.yaml", line_of_key(text, key)) + "robot." + key + ": " + value +
                                      " is out of range [-1, 1023]");
    }
    CHECK(config_error(with_value(base, key, "one")) == at_line("cell.yaml", line_of_key(base, key)) + "robot." + key +
                                                      ": expected an integer, got 'one'");
  }
}

TEST_CASE("rsi_spin_us must stay below half the cycle", "[config][rsi]") {
  const std::string base = sim_cell_text();
  REQUIRE(parse_cell_config(base, "cell.yaml").robot.cycle_ms == 4);
  CHECK(parse_cell_config(with_value(base, "rsi_spin_us", "1999"), "cell.yaml").robot.rsi_spin_us == 1999);
  const std::string text = with_value(base, "rsi_spin_us", "2000");
  CHECK(config_error(text) == at_line("cell.yaml", line_of_key(text, "rsi_spin_us")) +
                                  "robot.rsi_spin_us: 2000 must be below half the cycle (2000 us): the RSI "
                                  "thread spins up to twice this per cycle");
  CHECK_THAT(config_error(with_value(base, "rsi_spin_us", "-1")), Catch::Contains("robot.rsi_spin_us: -1 is out of range"));
  // At 12 ms (#IPO; max_step raised so that the top speed still fits one cycle) the bound is 6 ms.
  const std::string ipo = with_value(with_value(base, "cycle_ms", "12"), "max_step", "3.0");
  CHECK(parse_cell_config(with_value(ipo, "rsi_spin_us", "5999"), "cell.yaml").robot.rsi_spin_us == 5999);
  CHECK_THAT(config_error(with_value(ipo, "rsi_spin_us", "6000")),
             Catch::Contains("robot.rsi_spin_us: 6000 must be below half the cycle (6000 us)"));
}

TEST_CASE("rsi_standby_after_us must lie inside the cycle", "[config][rsi]") {
  const std::string base = sim_cell_text();
  CHECK(parse_cell_config(with_value(base, "rsi_standby_after_us", "3999"), "cell.yaml").robot.rsi_standby_after_us ==
        3999);
  const std::string text = with_value(base, "rsi_standby_after_us", "4000");
  CHECK(config_error(text) == at_line("cell.yaml", line_of_key(text, "rsi_standby_after_us")) +
                                  "robot.rsi_standby_after_us: 4000 must be below the cycle (4000 us): a standby "
                                  "reply after it is late anyway");
  const std::string zero = with_value(base, "rsi_standby_after_us", "0");
  CHECK(config_error(zero) == at_line("cell.yaml", line_of_key(zero, "rsi_standby_after_us")) +
                                  "robot.rsi_standby_after_us: 0 is out of range [1, 1000000]");
}

TEST_CASE("with the standby on, its CPU must not be the RSI thread's", "[config][rsi]") {
  const std::string base = with_value(with_value(sim_cell_text(), "rsi_cpu", "1"), "rsi_standby_cpu", "1");
  const std::string on = with_value(base, "rsi_standby_reply", "true");
  CHECK(config_error(on) == at_line("cell.yaml", line_of_key(on, "rsi_standby_cpu")) +
                                "robot.rsi_standby_cpu: 1 is robot.rsi_cpu too: with the standby reply on the two "
                                "threads need different CPUs, or a stop of that CPU stops both");
  // Without the standby there is no second thread to keep apart.
  CHECK(parse_cell_config(with_value(base, "rsi_standby_reply", "false"), "cell.yaml").robot.rsi_standby_cpu == 1);
  // Both unpinned is allowed (the standby then helps little, docs/BENCHMARKS.md, but it is no error).
  const std::string unpinned = with_value(with_value(on, "rsi_cpu", "-1"), "rsi_standby_cpu", "-1");
  CHECK(parse_cell_config(unpinned, "cell.yaml").robot.rsi_standby_reply);
}

TEST_CASE("each RSI thread key is required", "[config][rsi]") {
  const std::string base = sim_cell_text();
  for (const std::string key : {"rsi_cpu", "rsi_standby_cpu", "rsi_spin_us", "rsi_standby_after_us"}) {
    const std::string needle = "\n  " + key + ": ";
    const auto at = base.find(needle);
    REQUIRE(at != std::string::npos);
    std::string text = base;
    text.erase(at, text.find('\n', at + 1) - at);
    CHECK_THAT(config_error(text), Catch::EndsWith("robot: missing key '" + key + "'"));
  }
}
