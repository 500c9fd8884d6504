// Issue 6 fault test: pelletcelld is killed with SIGKILL while it carries the second pellet to a
// tube and restarted on the same state directory. The simulated coupler keeps the vacuum on, so
// the part stays on the cup; the journal's open step ("held") is resolved with the gripper's
// reading: the pellet is inserted once, not forgotten and not picked again; the counts survive
// the restart and equal the simulator's truth at the end.
#include <catch2/catch.hpp>
#include <chrono>
#include <thread>

#include "tests/cell_faults/fault_checks.h"

using namespace pelletcell::faults_test;

TEST_CASE("pelletcelld SIGKILLed mid-transfer and restarted: journal recovery, counts exact", "[faults][restart]") {
  constexpr int kPellets = 4;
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
    INFO("status before the kill: " << before.dump());
    REQUIRE(before.at("state") == "transfer");
    run.kill_daemon();
    std::this_thread::sleep_for(std::chrono::milliseconds(1200));  // truth.json is rewritten every 500 ms
    const nlohmann::json held = run.truth().at("held");
    CHECK_FALSE(held.is_null());  // the coupler kept the vacuum: the part is still on the cup

    run.start_daemon();
    const Status recovered = run.status();
    INFO("status after the restart: " << recovered.dump());
    CHECK(recovered.at("state") == "idle");
    CHECK(recovered.value("cause", "").find("open step held") != std::string::npos);
    CHECK(recovered.at("counters").at("inserted") == before.at("counters").at("inserted"));
    CHECK(recovered.at("counters").at("picks_ok") == before.at("counters").at("picks_ok"));
    CHECK(recovered.at("tube_fill") == before.at("tube_fill"));

    REQUIRE(run.call("start").contains("accepted"));
    const Status end = run.wait_for(
        [](const Status& s) {
          const std::string state = s.value("state", "");
          return state == "bin_empty" || state == "faulted" || state == "nothing_pickable" || state == "tubes_full";
        },
        240, "the end of the run");
    INFO("end status: " << end.dump());
    CHECK(end.at("state") == "bin_empty");
    CHECK(end.at("counters").at("dropped") == 0);
  });
  const nlohmann::json truth = run.truth();
  INFO(run.logs() << "\ntruth: " << truth.dump());
  CHECK(truth.at("events").at("picked") == kPellets);  // the held pellet was not picked again
  CHECK(run.logged_events("insert").size() == static_cast<std::size_t>(kPellets));  // one insert per pellet over both processes
  finish_and_check_counts(run, kPellets);
}
