// Issue 6 fault test: the vacuum is lost with a part on the cup (the simulator's `slip` as the
// second pellet is lifted: it falls back into the bin). The controller sees the part gone at its
// next check, records the drop (counted once, the cup switched off), rescans, picks that pellet
// again and empties the bin: every pellet inserted, the daemon's counts equal the truth.
#include <catch2/catch.hpp>

#include "tests/cell_faults/fault_checks.h"

using namespace pelletcell::faults_test;

TEST_CASE("vacuum lost in transfer: detected, the pellet accounted for, picked again", "[faults][vacuum]") {
  constexpr int kPellets = 4;
  CellRun run({"vacuum", kPellets, 3, {"on picked 2 slip"}});
  with_logs(run, [&] {
    REQUIRE(run.call("start").contains("accepted"));
    const nlohmann::json drop = run.wait_for_event(
        [](const nlohmann::json& e) { return e.value("kind", "") == "drop"; }, 180, "drop");
    INFO("drop event: " << drop.dump());
    CHECK(drop.value("where", "") != "restart");
    const Status end = wait_for_end(run);
    INFO("end status: " << end.dump());
    CHECK(end.at("state") == "bin_empty");
    const nlohmann::json& counters = end.at("counters");
    CHECK(counters.at("dropped") == 1);
    // The dropped pellet was picked a second time: one more successful pick than pellets.
    CHECK(counters.at("picks_ok") == kPellets + 1);
  });
  const nlohmann::json truth = run.truth();
  INFO(run.logs() << "\ntruth: " << truth.dump());
  CHECK(truth.at("events").at("slipped") == 1);
  CHECK(truth.at("events").at("picked") == kPellets + 1);
  CHECK(truth.at("events").at("fell_back").get<int>() + truth.at("events").at("lost").get<int>() == 1);
  CHECK(run.logged_events("drop").size() == 1);
  CHECK(run.logged_events("fault").empty());
  finish_and_check_counts(run, kPellets);
}
