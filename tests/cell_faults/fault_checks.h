#pragma once
// What every end-to-end fault test asserts at the end, and how it reports a failure: the cell
// emptied, the daemon exited 0, and its counts equal the simulator's truth pellet for pellet.
#include <catch2/catch.hpp>
#include <exception>
#include <filesystem>
#include <string>
#include <vector>

#include "tests/cell_faults/cell_run.h"

namespace pelletcell::faults_test {

// Shuts the cell down and checks the final counts; the logs go with any failure. Call it last:
// the run directory is removed when these checks pass.
inline void finish_and_check_counts(CellRun& run, int pellets) {
  const std::string daemon_end = run.finish();
  INFO(run.logs());
  CHECK(daemon_end == "exit 0");
  const nlohmann::json stats = run.final_stats();
  const nlohmann::json truth = run.truth();
  INFO("stats: " << stats.dump());
  INFO("truth: " << truth.dump());
  const std::string differ = disagreements(stats, truth, pellets);
  CHECK(differ == "");
  // The logs went with any failure above; a run that ends right leaves no directory behind.
  if (differ.empty() && daemon_end == "exit 0") std::filesystem::remove_all(run.dir());
}

// Waits for a state the cell rests in at the end of a run (bin_empty when all went well).
inline Status wait_for_end(CellRun& run, double timeout_s = 240) {
  return run.wait_for(
      [](const Status& s) {
        const std::string state = s.value("state", "");
        return state == "bin_empty" || state == "faulted" || state == "nothing_pickable" || state == "tubes_full";
      },
      timeout_s, "the end of the run");
}

// The known limit (docs/daemon.md, "Faults, end to end"): after an RSI session restarted away from
// robot.rsi_start (a daemon restart, or the robot's own restart after a correction step trip) a
// move the controller planned from robot.rsi_start is refused by the session's correction limit.
inline bool known_reach_fault(const Status& end) {
  return end.value("state", "") == "faulted" &&
         end.value("fault", "").find("robot.max_correction_angle") != std::string::npos;
}

// A run the known reach fault ended: every pellet is in the bin, in a tube or on the cup (none
// lost or dropped), and the daemon's counts agree with the world so far, tube by tube.
inline void finish_and_check_counts_so_far(CellRun& run) {
  const nlohmann::json truth = run.truth();
  const std::string daemon_end = run.finish();
  INFO(run.logs() << "\ntruth: " << truth.dump());
  CHECK(truth.at("in_bin").get<int>() + truth.at("events").at("inserted").get<int>() +
            (truth.at("held").is_null() ? 0 : 1) ==
        truth.at("pellets_initial").get<int>());
  CHECK(daemon_end == "exit 0");
  const nlohmann::json stats = run.final_stats();
  INFO("stats: " << stats.dump());
  CHECK(stats.at("inserted") == truth.at("events").at("inserted"));
  CHECK(stats.at("dropped") == 0);
  std::vector<int> truth_tubes;
  for (const auto& tube : truth.at("tubes")) truth_tubes.push_back(static_cast<int>(tube.size()));
  CHECK(stats.at("tubes").get<std::vector<int>>() == truth_tubes);
  CHECK(truth.at("lost").empty());
}

// Runs a test body; an exception (a wait that timed out, a refused command) fails the test with
// the run's logs instead of a bare message.
template <class Body>
void with_logs(CellRun& run, Body&& body) {
  try {
    body();
  } catch (const std::exception& e) {
    FAIL(e.what() << "\n" << run.logs());
  }
}

}  // namespace pelletcell::faults_test
