// pelletctl demo [--config cell.yaml] [--pellets N] [--seed S] [--out DIR] [--timeout S] [--faults FILE] [--json] [--quiet]
// The main job: empties a simulated bin through the real processes (pelletcell-sim and
// pelletcelld over real sockets) and prints the report (docs/demo.md). Progress goes to stderr,
// the report to stdout (JSON with --json). Exit 0 only when every pellet was inserted and the
// daemon's counts agree with the simulator's truth; 1 otherwise (the cause is printed and the
// children's logs stay in DIR); 2 bad arguments; 3 a bad config.
#include <iostream>

#include "core/config/config_loader.h"
#include "tools/pelletctl/args.h"
#include "tools/pelletctl/command.h"
#include "tools/pelletctl/demo_run.h"

namespace pelletcell::cli {
namespace {

DemoOptions options_from(const Args& args) {
  DemoOptions options;
  options.config_path = args.get("--config").value_or(default_config_path());
  const long pellets = args.get_int("--pellets", 30);
  if (pellets < 1 || pellets > 1000) throw UsageError("--pellets: expected 1..1000, got " + std::to_string(pellets));
  options.pellets = static_cast<int>(pellets);
  const long seed = args.get_int("--seed", 1);
  if (seed < 0) throw UsageError("--seed: expected a non-negative integer");
  options.seed = static_cast<std::uint64_t>(seed);
  options.out_dir = args.get("--out").value_or("run/demo");
  if (options.out_dir.empty()) throw UsageError("--out: expected a directory");
  options.timeout_s = args.get_positive("--timeout", 0.0 + 120.0 + 20.0 * options.pellets, "number of seconds");
  options.quiet = args.has("--quiet");
  options.faults_path = args.get("--faults").value_or("");
  if (args.get("--faults") && options.faults_path.empty()) throw UsageError("--faults: expected a fault script file");
  if (!args.positional().empty()) throw UsageError("unexpected argument '" + args.positional().front() + "'");
  return options;
}

int run(std::span<const std::string> raw) {
  const Args args(raw, {"--config", "--pellets", "--seed", "--out", "--timeout", "--faults"}, {"--json", "--quiet"});
  const DemoOptions options = options_from(args);
  const DemoOutcome outcome = run_demo(options);
  if (!outcome.report_json.empty()) {
    if (args.has("--json")) {
      std::cout << outcome.report_json << "\n";
    } else {
      std::cout << outcome.report_text << "report: " << outcome.report_path << "\n";
    }
  }
  if (!outcome.cause.empty()) std::cerr << "pelletctl demo: " << outcome.cause << "\n";
  const bool ok = outcome.bin_emptied && outcome.complete && outcome.cause.empty();
  if (!ok) {
    std::cerr << "pelletctl demo: FAILED; logs in " << DemoLayout(options.out_dir).dir
              << " (sim.log, daemon.log, events.jsonl)\n";
  }
  return ok ? kExitOk : kExitFailure;
}

const CommandRegistration registration{
    "demo", "empty a simulated bin through pelletcell-sim and pelletcelld, write and print the report", &run};

}  // namespace
}  // namespace pelletcell::cli
