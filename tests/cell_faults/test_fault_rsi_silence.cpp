// Issue 6 fault test: the robot falls silent on RSI (no telegram for 1.5 s, longer than
// robot.link_lost_cycles x cycle_ms = 200 ms) while it carries the second pellet. The daemon
// faults with the cause, stops the motion and keeps the vacuum on (the part stays on the cup);
// once the robot talks again the operator's `pelletctl reset` resumes the cycle: the held pellet
// is inserted without a second pick, the bin is emptied, the counts equal the truth. The silence
// outlasts the controller's Timeout, so its session ends with RSITimeout; the next one starts at
// robot.rsi_start after the KRL program's way back, carrying the part (docs/daemon.md, "Where an
// RSI session starts"): the reach the controller planned from robot.rsi_start holds.
#include <catch2/catch.hpp>
#include <chrono>
#include <thread>

#include "tests/cell_faults/fault_checks.h"

using namespace pelletcell::faults_test;

TEST_CASE("RSI silence: fault with the cause, safe state holding the part, reset resumes", "[faults][rsi]") {
  constexpr int kPellets = 4;
  CellRun run({"rsi", kPellets, 3, {"on picked 2 rsi_silence 1500"}});
  with_logs(run, [&] {
    REQUIRE(run.call("start").contains("accepted"));
    const Status faulted = run.wait_for(
        [](const Status& s) { return s.value("state", "") == "faulted" || s.value("state", "") == "bin_empty"; }, 180,
        "the RSI fault");
    INFO("faulted status: " << faulted.dump());
    REQUIRE(faulted.at("state") == "faulted");
    CHECK(faulted.value("fault", "").find("RSI") != std::string::npos);
    CHECK(faulted.value("cause", "") == faulted.value("fault", ""));
    // Safe state: the vacuum is kept with the part on the cup, and every other command waits for reset.
    const nlohmann::json gripper = faulted.at("devices").at("gripper");
    CHECK(gripper.at("part_present") == true);
    CHECK(gripper.at("vacuum_ok") == true);
    CHECK(run.try_call("start").find("reset first") != std::string::npos);
    std::this_thread::sleep_for(std::chrono::milliseconds(1200));  // truth.json is rewritten every 500 ms
    CHECK_FALSE(run.truth().at("held").is_null());

    // The operator resets once the robot talks again.
    run.wait_for([](const Status& s) { return s.at("devices").at("rsi").value("state", "") == "active"; }, 30,
                 "the RSI link back");
    std::string reply;
    CHECK(run.pelletctl({"reset"}, &reply) == 0);
    INFO("pelletctl reset: " << reply);
    const Status end = wait_for_end(run);
    INFO("end status: " << end.dump());
    CHECK(end.at("counters").at("dropped") == 0);
    CHECK(end.at("state") == "bin_empty");
  });
  const nlohmann::json truth = run.truth();
  INFO(run.logs() << "\ntruth: " << truth.dump());
  CHECK(truth.at("faults_applied") == 1);
  CHECK(truth.at("events").at("picked") == kPellets);  // the held pellet was not picked again
  CHECK(run.logged_events("fault").size() == 1);
  finish_and_check_counts(run, kPellets);
}

// The silence starts as the cup touches the second pellet in the pile, before the vacuum is
// switched on: the move onto the part never completes, so the fault comes with the cup on the
// part, vacuum off and the journal's pick_begin open. reset resolves it as an interrupted pick
// (a failed attempt, the cup backed out along the approach) and the cycle picks the pellet again.
TEST_CASE("RSI silence at the part: the interrupted pick resolved by reset, picked again", "[faults][rsi]") {
  constexpr int kPellets = 4;
  CellRun run({"rsi_seal", kPellets, 3, {"on sealed 2 rsi_silence 1500"}});
  with_logs(run, [&] {
    REQUIRE(run.call("start").contains("accepted"));
    const Status faulted = run.wait_for(
        [](const Status& s) { return s.value("state", "") == "faulted" || s.value("state", "") == "bin_empty"; }, 180,
        "the RSI fault");
    INFO("faulted status: " << faulted.dump());
    REQUIRE(faulted.at("state") == "faulted");
    CHECK(faulted.value("fault", "").find("RSI") != std::string::npos);
    CHECK(faulted.at("devices").at("gripper").at("part_present") == false);
    CHECK(faulted.at("counters").at("picks_ok") == 1);
    const int failed_before = faulted.at("counters").at("failed_picks");
    run.wait_for([](const Status& s) { return s.at("devices").at("rsi").value("state", "") == "active"; }, 30,
                 "the RSI link back");
    CHECK(run.pelletctl({"reset"}) == 0);
    const Status end = wait_for_end(run);
    INFO("end status: " << end.dump());
    CHECK(end.at("counters").at("dropped") == 0);
    CHECK(end.at("counters").at("failed_picks").get<int>() == failed_before + 1);  // the interrupted attempt
    CHECK(end.at("state") == "bin_empty");
  });
  const nlohmann::json truth = run.truth();
  INFO(run.logs() << "\ntruth: " << truth.dump());
  CHECK(truth.at("events").at("fell_back") == 0);
  CHECK(truth.at("events").at("picked") == kPellets);
  finish_and_check_counts(run, kPellets);
}
