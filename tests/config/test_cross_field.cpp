// Checks that involve more than one value, each reported at the line of the key it names.
#include "tests/config/sim_cell_text.h"

using namespace pelletcell;
using namespace pelletcell::test;
using Catch::Matchers::StartsWith;

namespace {
// Replaces `from` by `to` in sim-cell.yaml and returns the error together with where it should be.
struct Case {
  std::string message;
  std::string expected_prefix;
};
Case edit(const std::string& from, const std::string& to, const std::string& path,
          const std::string& line_needle = "") {
  const std::string base = sim_cell_text();
  const int line = line_of(base, line_needle.empty() ? from : line_needle);
  return {config_error(replaced(base, from, to)), at_line("cell.yaml", line) + path + ": "};
}
}  // namespace

TEST_CASE("bin box must not be inverted", "[config][cross]") {
  const Case c = edit("x_max: 560", "x_max: 400", "bin.x_max");
  CHECK(c.message == c.expected_prefix + "400 must be greater than bin.x_min (440)");
}

TEST_CASE("scanner range z_min < z_max", "[config][cross]") {
  const Case c = edit("z_max: 290", "z_max: 190", "scanner.z_max");
  CHECK(c.message == c.expected_prefix + "190 must be greater than scanner.z_min (190)");
}

TEST_CASE("tube must be wider than the pellet", "[config][cross]") {
  const Case c = edit("inner_diameter: 12.6", "inner_diameter: 11.9", "tubes.inner_diameter");
  CHECK(c.message == c.expected_prefix + "11.9 must be greater than pellet.diameter (12)");
}

TEST_CASE("tube mouths may not overlap", "[config][cross]") {
  const Case c = edit("{x: 700, y: -36, z: 180}", "{x: 700, y: -50, z: 180}", "tubes.mouths[1]");
  CHECK(c.message == c.expected_prefix +
                         "is 10 mm from tubes.mouths[0], closer than tubes.inner_diameter (12.6)");
}

TEST_CASE("cycle_ms is 4 or 12", "[config][cross]") {
  const Case c = edit("cycle_ms: 4 ", "cycle_ms: 8 ", "robot.cycle_ms");
  CHECK(c.message == c.expected_prefix + "8 must be 4 (#IPO_FAST) or 12 (#IPO)");
}

TEST_CASE("per-cycle step must allow the top speed", "[config][cross]") {
  const Case c = edit("max_step: 2.0", "max_step: 0.5", "robot.max_step");
  CHECK(c.message ==
        c.expected_prefix +
            "0.5 is less than one cycle at robot.max_speed_mm_s (1 mm per 4 ms cycle)");
}

TEST_CASE("link loss must be noticed before the controller times out", "[config][cross]") {
  const Case c = edit("link_lost_cycles: 50", "link_lost_cycles: 150", "robot.link_lost_cycles");
  CHECK_THAT(c.message,
             StartsWith(c.expected_prefix + "150 must not exceed robot.rsi_timeout_cycles (100)"));
}

TEST_CASE("workspace must contain the bin, tubes and home", "[config][cross]") {
  // Workspace x 300..800; a bin reaching x = 900 sticks out.
  const Case bin = edit("x_max: 560", "x_max: 900", "bin.x_max");
  CHECK(bin.message == bin.expected_prefix + "900 is outside the robot workspace (x 300..800)");
  // Bin floor at 100: walls 650 high reach above the workspace ceiling at 700.
  const Case top = edit("wall_height: 60", "wall_height: 650", "bin.wall_height");
  CHECK(top.message ==
        top.expected_prefix + "the bin top at z = 750 is outside the robot workspace (z 100..700)");
  const Case tube = edit("{x: 700, y: 60, z: 180}", "{x: 850, y: 60, z: 180}", "tubes.mouths[5]");
  CHECK(tube.message ==
        tube.expected_prefix + "x = 850 is outside the robot workspace (x 300..800)");
  const Case home =
      edit("home: {x: 500, y: 0, z: 500", "home: {x: 500, y: 0, z: 750", "robot.home");
  CHECK(home.message ==
        home.expected_prefix + "z = 750 is outside the robot workspace (z 100..700)");
}

TEST_CASE("workspace boxes must not be inverted", "[config][cross]") {
  const Case c = edit("y_min: -300, y_max: 300", "y_min: 300, y_max: -300", "robot.workspace.y_max",
                      "workspace: {");
  CHECK(c.message == c.expected_prefix + "-300 must be greater than robot.workspace.y_min (300)");
}

TEST_CASE("targets beyond the total correction are refused", "[config][cross]") {
  // Start pose (500, 0, 500); the first bin floor corner (440, -40, 100) is ~406 mm away.
  const Case c = edit("max_correction: 800", "max_correction: 300", "bin", "bin:\n");
  CHECK_THAT(c.message, StartsWith(c.expected_prefix + "the floor corner (440, -40) is 406."));
  CHECK_THAT(c.message, Catch::Matchers::EndsWith("beyond robot.max_correction (300)"));
}

TEST_CASE("gripper addresses and cup size", "[config][cross]") {
  const Case coil = edit("close: 3}", "close: 1}", "gripper.coils.close", "coils: {");
  CHECK(coil.message == coil.expected_prefix + "1 is already used by gripper.coils.blow_off");
  const Case input = edit("closed_reached: 3,", "closed_reached: 0,",
                          "gripper.discrete_inputs.closed_reached", "discrete_inputs: {");
  CHECK(input.message ==
        input.expected_prefix + "0 is already used by gripper.discrete_inputs.vacuum_ok");
  const Case cup = edit("cup_diameter: 8", "cup_diameter: 12", "gripper.cup_diameter");
  CHECK_THAT(cup.message,
             StartsWith(cup.expected_prefix + "12 must be smaller than pellet.diameter (12)"));
  // A two-finger tool has no cup to seal, so the same value passes.
  std::string two_finger = replaced(sim_cell_text(), "cup_diameter: 8", "cup_diameter: 12");
  two_finger = replaced(two_finger, "tool: vacuum", "tool: two_finger");
  CHECK(parse_cell_config(two_finger, "cell.yaml").gripper.tool == "two_finger");
}

TEST_CASE("watchdog time must fit its register", "[config][cross]") {
  const std::string from = "watchdog: {register: -1, time_ms: 0, unit_ms: 100}";
  // 700 s at 10 ms per count is 70000 counts, more than a 16-bit register holds.
  const Case c = edit(from, "watchdog: {register: 4096, time_ms: 700000, unit_ms: 10}",
                      "gripper.watchdog.time_ms");
  CHECK(c.message == c.expected_prefix +
                         "700000 needs 70000 counts of gripper.watchdog.unit_ms; a register "
                         "holds at most 65535");
  // Unprogrammed (register -1), the same time is not checked.
  const std::string unprogrammed =
      replaced(sim_cell_text(), from, "watchdog: {register: -1, time_ms: 700000, unit_ms: 10}");
  CHECK(parse_cell_config(unprogrammed, "cell.yaml").gripper.watchdog_time_ms == 700000);
}

TEST_CASE("addresses and names that go onto the wire are checked", "[config][cross]") {
  const Case rsi = edit("rsi_listen_address: 127.0.0.1", "rsi_listen_address: 127.0.0.256",
                        "robot.rsi_listen_address");
  CHECK(rsi.message == rsi.expected_prefix + "'127.0.0.256' is not an IPv4 address like 127.0.0.1");
  for (const char* bad : {"localhost", "1.2.3", "1.2.3.4.5", "01.2.3.4", "1..2.3", "1.2.3.4."}) {
    INFO(bad);
    const Case gripper = edit("  address: 127.0.0.1\n  port: 1502",
                              std::string("  address: ") + bad + "\n  port: 1502", "gripper.address");
    CHECK_THAT(gripper.message, StartsWith(gripper.expected_prefix));
    const Case scanner = edit("  address: 127.0.0.1            # profile source",
                              std::string("  address: ") + bad + "  # profile source", "scanner.address");
    CHECK_THAT(scanner.message, StartsWith(scanner.expected_prefix));
  }
  const Case sentype = edit("sentype: ImFree", "sentype: \"Im Free\"", "robot.sentype");
  CHECK_THAT(sentype.message, StartsWith(sentype.expected_prefix + "'Im Free' must be"));
}

TEST_CASE("principal point inside the image, classes ordered", "[config][cross]") {
  const Case cx = edit("cx_px: 640", "cx_px: 1280", "camera.cx_px");
  CHECK(cx.message == cx.expected_prefix + "1280 must be inside the image (width_px 1280)");
  const Case classes =
      edit("lying_min_tilt: 75", "lying_min_tilt: 10", "classification.lying_min_tilt");
  CHECK(classes.message ==
        classes.expected_prefix + "10 must be greater than classification.standing_max_tilt (15)");
}
