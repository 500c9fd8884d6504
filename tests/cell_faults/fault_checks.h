#pragma once
// What every end-to-end fault test asserts at the end, and how it reports a failure: the cell
// emptied, the daemon exited 0, and its counts equal the simulator's truth pellet for pellet.
#include <catch2/catch.hpp>
#include <exception>
#include <filesystem>
#include <string>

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
