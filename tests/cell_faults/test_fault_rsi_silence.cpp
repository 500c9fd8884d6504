// Issue 6 fault test: the robot falls silent on RSI (no telegram for 1.5 s, longer than
// robot.link_lost_cycles x cycle_ms = 200 ms) while it carries the second pellet. The daemon
// faults with the cause, stops the motion and keeps the vacuum on (the part stays on the cup);
// once the robot talks again the operator's `pelletctl reset` resumes the cycle: the held pellet
// is inserted without a second pick, the bin is emptied, the counts equal the truth.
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
  CHECK(truth.at("faults_applied") == 1);
  CHECK(truth.at("events").at("picked") == kPellets);  // the held pellet was not picked again
  CHECK(run.logged_events("fault").size() == 1);
  finish_and_check_counts(run, kPellets);
}
