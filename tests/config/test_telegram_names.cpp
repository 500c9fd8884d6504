// robot.telegram: the RSI element names load from the file, strictly like the rest of it.
#include "tests/config/sim_cell_text.h"

using namespace pelletcell;
using namespace pelletcell::test;
using Catch::Matchers::Contains;

TEST_CASE("the shipped cell declares KUKA's telegram names", "[config][telegram]") {
  const auto telegram = load_cell_config(sim_cell_path()).robot.telegram;
  const RsiTelegramSpec kuka;
  CHECK(telegram.rob_root == "Rob");
  CHECK(telegram.actual_pose == kuka.actual_pose);
  CHECK(telegram.setpoint_axes == kuka.setpoint_axes);
  CHECK(telegram.ipoc == "IPOC");
  CHECK(telegram.cart_correction == "RKorr");
  CHECK(telegram.axis_correction.empty());
  CHECK(telegram.stop == "Stop");
  CHECK(telegram.digital_inputs.empty());
}

TEST_CASE("other telegram names, an axis correction and digital inputs load as written", "[config][telegram]") {
  std::string text = sim_cell_text();
  text = replaced(text, "actual_pose: RIst", "actual_pose: RIst2");
  text = replaced(text, "axis_correction: \"\"", "axis_correction: AK");
  text = replaced(text, "stop: Stop", "stop: \"\"");
  text = replaced(text, "digital_inputs: []", "digital_inputs: [DiL, Digin]");
  const auto telegram = parse_cell_config(text, "cell.yaml").robot.telegram;
  CHECK(telegram.actual_pose == "RIst2");
  CHECK(telegram.axis_correction == "AK");
  CHECK(telegram.stop.empty());
  CHECK(telegram.digital_inputs == std::vector<std::string>{"DiL", "Digin"});
}

TEST_CASE("bad telegram names are refused at their line", "[config][telegram][errors]") {
  const std::string base = sim_cell_text();
  SECTION("not an XML name") {
    const int line = line_of(base, "actual_pose: RIst");
    CHECK_THAT(config_error(replaced(base, "actual_pose: RIst", "actual_pose: \"R Ist\"")),
               Contains(at_line("cell.yaml", line) + "robot.telegram.actual_pose: 'R Ist' must be 1 to 64"));
  }
  SECTION("a required name left empty") {
    const int line = line_of(base, "ipoc: IPOC");
    CHECK_THAT(config_error(replaced(base, "ipoc: IPOC", "ipoc: \"\"")),
               Contains(at_line("cell.yaml", line) + "robot.telegram.ipoc") && Contains("must not be empty"));
  }
  SECTION("two elements of the robot's telegram with one name") {
    const int line = line_of(base, "setpoint_pose: RSol");
    CHECK_THAT(config_error(replaced(base, "setpoint_pose: RSol", "setpoint_pose: RIst")),
               Contains(at_line("cell.yaml", line) + "robot.telegram.setpoint_pose: 'RIst' is already the name of "
                                                     "robot.telegram.actual_pose"));
  }
  SECTION("a digital input named like the IPOC") {
    CHECK_THAT(config_error(replaced(base, "digital_inputs: []", "digital_inputs: [IPOC]")),
               Contains("robot.telegram.digital_inputs: 'IPOC' is already the name of robot.telegram.ipoc"));
  }
  SECTION("more than 8 digital inputs, or not a list") {
    CHECK_THAT(config_error(replaced(base, "digital_inputs: []", "digital_inputs: [a, b, c, d, e, f, g, h, i]")),
               Contains("robot.telegram.digital_inputs: has 9 items, at most 8"));
    CHECK_THAT(config_error(replaced(base, "digital_inputs: []", "digital_inputs: DiL")),
               Contains("robot.telegram.digital_inputs: expected a list"));
  }
  SECTION("a missing or unknown key") {
    CHECK_THAT(config_error(replaced(base, "    message: EStr\n", "")), Contains("missing key 'message'"));
    CHECK_THAT(config_error(replaced(base, "    message: EStr\n", "    mesage: EStr\n")), Contains("mesage"));
  }
}
