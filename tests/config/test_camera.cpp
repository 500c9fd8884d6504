// The camera section: the shipped values, and each added key read strictly (bad choice, port,
// rate, a missing key) with the file, line and path in the message.
#include "tests/config/sim_cell_text.h"

using namespace pelletcell;
using namespace pelletcell::test;
using Catch::Matchers::Contains;

namespace {
const std::string kDriverLine = "driver: sim\n";
}

TEST_CASE("sim-cell.yaml camera stream, exposure and timeout", "[config][camera]") {
  const CameraSpec c = load_cell_config(sim_cell_path()).camera;
  CHECK(c.driver == "sim");
  CHECK(c.address == "127.0.0.1");
  CHECK(c.port == 32002);
  CHECK(c.replay_dir.empty());
  CHECK(c.exposure_us == 2000);
  CHECK(c.frame_rate_hz == 5);
  CHECK(c.timeout_ms == 2000);
}

TEST_CASE("camera keys are read strictly", "[config][camera]") {
  const std::string base = sim_cell_text();
  const int driver = line_of(base, kDriverLine);
  CHECK(config_error(replaced(base, kDriverLine, "driver: gige\n")) ==
        at_line("cell.yaml", driver) + "camera.driver: 'gige' is not one of: sim, replay, aravis");

  const int port = line_of(base, "port: 32002");
  CHECK(config_error(replaced(base, "port: 32002", "port: 0")) ==
        at_line("cell.yaml", port) + "camera.port: 0 is out of range [1, 65535]");

  const int rate = line_of(base, "frame_rate_hz: 5 ");
  CHECK(config_error(replaced(base, "frame_rate_hz: 5 ", "frame_rate_hz: 0 ")) ==
        at_line("cell.yaml", rate) + "camera.frame_rate_hz: 0 is out of range (0, 1000]");

  const int exposure = line_of(base, "exposure_us: 2000");
  CHECK(config_error(replaced(base, "exposure_us: 2000", "exposure_us: -1")) ==
        at_line("cell.yaml", exposure) + "camera.exposure_us: -1 is out of range (0, 10000000]");

  CHECK_THAT(config_error(replaced(base, "  timeout_ms: 2000              # connect + one grab\n", "")),
             Contains("camera") && Contains("timeout_ms"));
}

TEST_CASE("camera replay directory is kept as written", "[config][camera]") {
  const std::string text = replaced(replaced(sim_cell_text(), kDriverLine, "driver: replay\n"), "replay_dir: \"\"",
                                    "replay_dir: /data/frames");
  const CameraSpec c = parse_cell_config(text, "cell.yaml").camera;
  CHECK(c.driver == "replay");
  CHECK(c.replay_dir == "/data/frames");
}
