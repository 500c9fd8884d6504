// Issue 6 fault test: the Modbus server (the gripper's I/O coupler) goes down and comes back in
// the middle of a run, once at a seal (the controller is waiting for vacuum ok) and once while a
// part is carried (the coupler keeps its outputs: the part stays on the cup). The gripper driver
// reconnects, the cell rides the outage out without a fault, and no pellet is lost or counted
// wrongly: every pellet inserted, the daemon's counts equal the simulator's truth.
#include <catch2/catch.hpp>
#include <chrono>
#include <thread>

#include "tests/cell_faults/fault_checks.h"

using namespace pelletcell::faults_test;

TEST_CASE("Modbus server down and back mid-run: reconnect, the run goes on, no lost pellet", "[faults][modbus]") {
  constexpr int kPellets = 4;
  CellRun run({"modbus", kPellets, 3, {"on sealed 2 modbus_down 1500", "on picked 3 modbus_down 1500"}});
  with_logs(run, [&] {
    REQUIRE(run.call("start").contains("accepted"));
    const Status end = wait_for_end(run);
    INFO("end status: " << end.dump());
    CHECK(end.at("state") == "bin_empty");
    CHECK(end.at("counters").at("dropped") == 0);
  });
  const nlohmann::json truth = run.truth();
  INFO(run.logs());
  CHECK(truth.at("faults_applied") == 2);  // both outages happened
  const std::string sim_log = run.sim_log();
  CHECK(sim_log.find("modbus_down") != std::string::npos);
  // Never faulted: the outages were ridden out.
  CHECK(run.logged_events("fault").empty());
  CHECK(run.logged_events("drop").empty());
  finish_and_check_counts(run, kPellets);
}

// Longer than the ride-out (5 s) with a part on the cup: the cell cannot tell whether it still
// holds the part, so it faults rather than guess (a guessed drop would count a pellet that is
// still on the cup); the coupler keeps the vacuum. Once the link is back, reset resumes: the
// journal's open step (held) with the part present is inserted, not picked again.
TEST_CASE("Modbus down longer than the ride-out while holding: fault, part kept, reset inserts it", "[faults][modbus]") {
  constexpr int kPellets = 4;
  CellRun run({"modbus_long", kPellets, 3, {"on picked 2 modbus_down 9000"}});
  with_logs(run, [&] {
    REQUIRE(run.call("start").contains("accepted"));
    const Status faulted = run.wait_for(
        [](const Status& s) { return s.value("state", "") == "faulted" || s.value("state", "") == "bin_empty"; }, 180,
        "the gripper fault");
    INFO("faulted status: " << faulted.dump());
    REQUIRE(faulted.at("state") == "faulted");
    CHECK_THAT(faulted.value("fault", ""), Catch::Contains("cannot tell whether the part is still on the cup"));
    CHECK(faulted.at("counters").at("dropped") == 0);
    std::this_thread::sleep_for(std::chrono::milliseconds(1200));  // truth.json is rewritten every 500 ms
    CHECK_FALSE(run.truth().at("held").is_null());

    run.wait_for([](const Status& s) { return s.at("devices").at("gripper").value("connected", false); }, 30,
                 "the gripper link back");
    std::string reply;
    CHECK(run.pelletctl({"reset"}, &reply) == 0);
    const Status end = wait_for_end(run);
    INFO("end status: " << end.dump());
    CHECK(end.at("state") == "bin_empty");
    CHECK(end.at("counters").at("dropped") == 0);
  });
  const nlohmann::json truth = run.truth();
  INFO(run.logs() << "\ntruth: " << truth.dump());
  CHECK(truth.at("events").at("picked") == kPellets);  // the held pellet was not picked again
  CHECK(run.logged_events("drop").empty());
  finish_and_check_counts(run, kPellets);
}
