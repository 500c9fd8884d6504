#pragma once
// The demo's report: the daemon's `stats` reply and the simulator's truth file combined into the
// keys of issue 6, with the cross-checks between the two (see docs/demo.md for every definition).
// Pure functions: JSON in, JSON out; missing or mistyped inputs are FileFormatError.
#include <nlohmann/json_fwd.hpp>
#include <string>

namespace pelletcell::artifacts {

// stats: the `result` of the daemon's `stats` command (counters at top level or under
// "counters"; tube fill as "tube_fill" or "tubes"). truth: pelletcell-sim's --truth file.
// run_seconds: wall time from the accepted `start` to `bin_empty` (or to the end of the run);
// used for mean_cycle_s only when the daemon's stats carry no "mean_cycle_s" of their own.
// The report has exactly the keys, plus "errors" (a list of strings) only when the
// daemon's and the truth's counts disagree.
nlohmann::json build_report(const nlohmann::json& stats, const nlohmann::json& truth, double run_seconds);

// Every pellet of the bin inserted and no cross-check error.
bool report_complete(const nlohmann::json& report);

// The report for a person, one figure a line.
std::string format_report(const nlohmann::json& report);

}  // namespace pelletcell::artifacts
