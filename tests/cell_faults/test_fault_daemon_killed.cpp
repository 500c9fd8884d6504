// Issue 6 fault test: pelletcelld is killed with SIGKILL with a part on the cup and restarted on
// the same state directory. The simulated coupler keeps the vacuum on, so the part stays on the
// cup; the journal's open step ("held") is resolved with the gripper's reading: the pellet is
// inserted once, not forgotten and not picked again; the counts survive the restart and equal the
// simulator's truth at the end. The robot's next RSI session starts at robot.rsi_start after the
// KRL program's way back, carrying the part, so the reach the controller plans from there holds
// (docs/daemon.md, "Where an RSI session starts"; before, a session restarted with the cup turned
// and a later move was refused by robot.max_correction_angle).
#include <catch2/catch.hpp>
#include <chrono>
#include <thread>

#include "tests/cell_faults/fault_checks.h"

using namespace pelletcell::faults_test;

namespace {

constexpr int kPellets = 4;

// After the kill: the restarted daemon recovers the journal and, on start, finishes the held part
// and the bin.
void restart_and_empty(CellRun& run, const Status& before) {
  const Status recovered = run.status();
  INFO("status before the kill: " << before.dump());
  INFO("status after the restart: " << recovered.dump());
  CHECK(recovered.at("state") == "idle");
  CHECK(recovered.value("cause", "").find("open step held") != std::string::npos);
  CHECK(recovered.at("devices").at("gripper").at("part_present") == true);
  CHECK(recovered.at("counters").at("inserted") == before.at("counters").at("inserted"));
  CHECK(recovered.at("counters").at("picks_ok") == before.at("counters").at("picks_ok"));
  CHECK(recovered.at("tube_fill") == before.at("tube_fill"));

  REQUIRE(run.call("start").contains("accepted"));
  const Status end = wait_for_end(run);
  INFO("end status: " << end.dump());
  CHECK(end.at("counters").at("dropped") == 0);
  CHECK(end.at("state") == "bin_empty");
}

void check_counts(CellRun& run) {
  const nlohmann::json truth = run.truth();
  INFO(run.logs() << "\ntruth: " << truth.dump());
  // Nothing picked twice, one insert per inserted pellet over both processes (events.jsonl is
  // appended by each).
  CHECK(truth.at("events").at("picked").get<int>() <= kPellets);
  CHECK(run.logged_events("insert").size() == truth.at("events").at("inserted").get<std::size_t>());
  CHECK(truth.at("events").at("picked") == kPellets);
  finish_and_check_counts(run, kPellets);
}

}  // namespace

// Restarted at once, as a supervisor does: the new daemon first meets the dead one's dying RSI
// session (Delay near Timeout, the turned cup's correction in force); it holds that correction,
// ends the session and waits for the next one, which starts at robot.rsi_start.
TEST_CASE("pelletcelld SIGKILLed mid-transfer and restarted at once: journal recovery, counts exact", "[faults][restart]") {
  CellRun run({"kill", kPellets, 3, {}});
  with_logs(run, [&] {
    REQUIRE(run.call("start").contains("accepted"));
    int transfers = 0;
    run.wait_for_event(
        [&](const nlohmann::json& e) {
          return e.value("kind", "") == "state" && e.value("to", "") == "transfer" && ++transfers == 2;
        },
        180, "the second transfer");
    std::this_thread::sleep_for(std::chrono::milliseconds(300));  // on the way to the tube
    const Status before = run.status();
    REQUIRE(before.at("state") == "transfer");
    run.kill_daemon(false);
    std::this_thread::sleep_for(std::chrono::milliseconds(100));  // systemd's RestartSec default
    run.start_daemon();
    std::this_thread::sleep_for(std::chrono::milliseconds(600));  // truth.json is rewritten every 500 ms
    CHECK_FALSE(run.truth().at("held").is_null());  // the coupler kept the vacuum: the part is on the cup
    restart_and_empty(run, before);
  });
  check_counts(run);
}

// Killed right after the third successful pick (`picked` journalled, the cup sealed on the part
// in the pile or on the lift): the cup is on the approach line, so after the restart it backs out
// along the approach (not sideways through the pile) before the transfer.
TEST_CASE("pelletcelld SIGKILLed with the part on the cup at the pile: backs out, inserts once", "[faults][restart]") {
  CellRun run({"kill_pick", kPellets, 3, {}});
  with_logs(run, [&] {
    REQUIRE(run.call("start").contains("accepted"));
    int picks = 0;
    run.wait_for_event(
        [&](const nlohmann::json& e) { return e.value("kind", "") == "pick" && e.value("ok", false) && ++picks == 3; },
        240, "the third successful pick");
    const Status before = run.status();
    run.kill_daemon();
    run.start_daemon();
    restart_and_empty(run, before);
  });
  check_counts(run);
}
