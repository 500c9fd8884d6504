// The whole cycle on a small simulated bin: scan, detect, pick, insert, rescan until empty.
#include <catch2/catch.hpp>
#include <algorithm>
#include <cstdlib>
#include <iostream>
#include <numeric>

#include "harness.h"
#include "world_devices.h"

using namespace pelletcell;
using namespace pelletcell::cell;
using namespace pelletcell::cell::testing;

TEST_CASE("a 10-pellet bin is emptied into the tubes and every count matches the world", "[cell][cycle]") {
  const CellConfig config = sim_cell_config();
  // Seeds 3-5 and 8-12 empty completely; 1, 2, 6, 7 keep a pellet the planner refuses (test below).
  WorldCellDevices devices(config, small_pile(config, 10, 3), 11);
  MemoryJournalStore store;
  Recorder recorder;
  CellController controller(config, devices, store, recorder);
  recorder.controller = &controller;
  REQUIRE(controller.command("start").empty());
  controller.run();

  const CellStatus status = controller.status();
  INFO("last cause: " << status.cause);
  CHECK(recorder.entered("bin_empty"));
  sim::CellWorld& world = devices.world();
  CHECK(world.pile().pellets.empty());
  CHECK(world.lost_pellets().empty());
  CHECK(devices.count(sim::WorldEventKind::jammed) == 0);
  CHECK(devices.inserted_in_tubes() == 10);
  const CellCounters& c = status.counters;
  CHECK(c.inserted == 10);
  CHECK(c.picks_ok == c.inserted + c.dropped);
  CHECK(c.picks_attempted == c.picks_ok + c.failed_picks);
  CHECK(c.scans == recorder.scans_seen);
  for (int t = 0; t < world.tube_count(); ++t) {
    CHECK(status.tube_fill[static_cast<std::size_t>(t)] == static_cast<int>(world.tube(t).contents.size()));
  }
  CHECK(static_cast<int>(recorder.of_kind("insert").size()) == 10);
  CHECK(devices.count(sim::WorldEventKind::inserted) == 10);
  if (std::getenv("CELL_TEST_VERBOSE")) {
    for (const auto& j : recorder.events) std::cerr << j.dump() << "\n";
    for (const auto& e : devices.events())
      std::cerr << "world " << sim::to_string(e.kind) << " pellet " << e.pellet << " tube " << e.tube << " " << e.detail << "\n";
    for (const auto& p : world.pile().pellets)
      std::cerr << "left " << p.id << " at " << p.pose.center_mm.transpose() << " axis " << p.pose.axis.transpose()
                << " exposed " << p.exposed_fraction << "\n";
  }
  WARN("scans " << c.scans << ", attempts " << c.picks_attempted << ", failed " << c.failed_picks << ", dropped "
                << c.dropped << ", scan cache misses " << devices.scans);
}

TEST_CASE("a pellet the planner never accepts ends in nothing_pickable, not bin_empty", "[cell][cycle]") {
  // Seed 7 leaves one pellet leaning 36 deg on a wall (beyond cup_max_tilt 30) once the rest are in.
  // The recovery views themselves: with picking.infer_empty the last batch's scan may already
  // prove that pellet out of reach and end without them (test_empty_proof.cpp).
  CellConfig config = sim_cell_config();
  config.picking.infer_empty = false;
  WorldCellDevices devices(config, small_pile(config, 10, 7), 11);
  MemoryJournalStore store;
  Recorder recorder;
  CellController controller(config, devices, store, recorder);
  recorder.controller = &controller;
  REQUIRE(controller.command("start").empty());
  controller.run();
  CHECK(recorder.entered("nothing_pickable"));
  CHECK_FALSE(recorder.entered("bin_empty"));
  const CellStatus status = controller.status();
  const int left = static_cast<int>(devices.world().pile().pellets.size());
  CHECK(left >= 1);
  CHECK(status.counters.inserted == 10 - left);
  CHECK(devices.inserted_in_tubes() == 10 - left);
  // The last scans: the normal scan, then each view it does not use (here the passes of 0..2 not in
  // picking.scan_passes), the same pile with nothing pickable in any of them.
  const auto scans = recorder.of_kind("scan");
  std::vector<int> recovery_views;
  for (int pass = 0; pass <= 2; ++pass)
    if (std::find(config.picking.scan_passes.begin(), config.picking.scan_passes.end(), pass) ==
        config.picking.scan_passes.end())
      recovery_views.push_back(pass);
  const std::size_t tail = std::min<std::size_t>(recovery_views.size(), config.picking.max_recovery_scans) + 1;
  REQUIRE(scans.size() >= tail);
  CHECK(scans[scans.size() - tail]["passes"].get<std::vector<int>>() == config.picking.scan_passes);
  for (std::size_t i = scans.size() - tail; i < scans.size(); ++i) {
    CHECK(scans[i]["batch"].empty());
    CHECK(scans[i]["detections"].get<int>() >= 1);
  }
  for (std::size_t k = 1; k < tail; ++k) {
    CHECK(scans[scans.size() - tail + k]["passes"].get<std::vector<int>>() == std::vector<int>{recovery_views[k - 1]});
  }
}

TEST_CASE("a pellet that cannot be turned upright within the RSI correction limit is not picked", "[cell][cycle]") {
  CellConfig config = sim_cell_config();
  config.robot.max_correction_deg = 60;  // a 90 deg turn upright is beyond it
  WorldCellDevices devices(config, small_pile(config, 4, 5), 11);
  MemoryJournalStore store;
  Recorder recorder;
  CellController controller(config, devices, store, recorder);
  recorder.controller = &controller;
  REQUIRE(controller.command("start").empty());
  controller.run();
  CHECK_FALSE(recorder.entered("faulted"));
  int refused = 0;
  for (const auto& scan : recorder.of_kind("scan"))
    for (const auto& [detection, reason] : scan["not_pickable"].items())
      refused += reason.get<std::string>().find("no reachable upright release") != std::string::npos;
  CHECK(refused > 0);
  // Whatever it picked went in; what it refused is still in the bin, none on the cup.
  CHECK(controller.status().counters.inserted == devices.inserted_in_tubes());
  CHECK_FALSE(devices.world().held_pellet().has_value());
  CHECK(devices.inserted_in_tubes() + static_cast<int>(devices.world().pile().pellets.size()) == 4);
}
