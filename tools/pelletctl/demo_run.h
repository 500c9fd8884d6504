#pragma once
// pelletctl demo end to end: a fresh run directory, the config copy with free ports,
// pelletcell-sim and pelletcelld as children, `start`, following the cell until the bin is empty
// (or it faults, stalls or times out), `stats`, `shutdown`, SIGTERM to the simulator, then
// report.json from the daemon's stats and the simulator's truth (docs/demo.md).
#include <cstdint>
#include <optional>
#include <string>

namespace pelletcell::cli {

struct DemoOptions {
  std::string config_path;       // the cell description to copy
  int pellets = 30;
  std::uint64_t seed = 1;
  std::string out_dir = "run/demo";
  double timeout_s = 0;          // 0: 120 s + 20 s per pellet
  double stall_s = 60;           // no state or count change for this long in a waiting state: give up
  bool quiet = false;            // no progress lines on stderr
  std::string faults_path;       // pelletcell-sim --faults FILE ("" = none): a scripted fault run
};

struct DemoOutcome {
  bool bin_emptied = false;      // the daemon reported bin_empty
  std::string cause;             // why the run ended otherwise ("" when bin_emptied)
  std::string report_path;       // empty when no report could be built
  std::string report_json;       // pretty JSON text of the report, when built
  std::string report_text;       // format_report, when built
  bool complete = false;         // report_complete: every pellet inserted, counts agree
};

// Throws UsageError for an unusable --out, ConfigError for a bad config, DeviceError when a
// child cannot be started at all. Everything after the children started is an outcome.
DemoOutcome run_demo(const DemoOptions& options);

// Paths of the run directory, one definition for the command, its tests and docs/demo.md.
struct DemoLayout {
  explicit DemoLayout(const std::string& out_dir);
  std::string dir, config, truth, state_dir, socket, sim_log, daemon_log, report;
};

}  // namespace pelletcell::cli
