// Whole bins as pelletcell-sim generates them (sim::generate_pile with its defaults), run by the
// controller against the simulated world in virtual time: the demo's piles without its processes.
#include <catch2/catch.hpp>
#include <cstdio>
#include <cstdlib>
#include <iostream>

#include "bin_run.h"

using namespace pelletcell;
using namespace pelletcell::cell;
using namespace pelletcell::cell::testing;

// The target. Its last two pellets sit in the x_min / y_max corner, one leaning 15 deg on
// the other with its top-line normal toward the x_min wall: the turned mantle pick takes it.
TEST_CASE("the default demo bin (30 pellets, seed 1) is emptied", "[cell][bins]") {
  BinRun run(30, 1);
  run.run();
  const CellStatus status = run.controller.status();
  INFO("last cause: " << status.cause);
  CHECK(run.recorder.entered("bin_empty"));
  CHECK(run.devices.world().pile().pellets.empty());
  CHECK(run.devices.inserted_in_tubes() == 30);
  CHECK(status.counters.inserted == 30);
}

// picking.turned_after_batch: the default bin's first batches leave a wall-blocked pellet that no
// batch pick comes near; it is picked from the same scan with the cup turned on its mantle, so the
// rescan that would only show it again is not made. Same bin with the option off: more scans.
// Both with picking.turned_in_plan off: with it the planner turns the cup for that pellet inside
// the batch itself, and nothing is left for the recovery pick.
TEST_CASE("a wall-blocked pellet the batch left untouched is picked from the same scan", "[cell][bins]") {
  CellConfig on_config = sim_cell_config();
  on_config.picking.turned_in_plan = false;
  BinRun on(on_config, 30, 1);
  REQUIRE(on.config.picking.turned_after_batch);
  on.run();
  int after_batch = 0;
  for (const auto& e : on.recorder.events)
    if (e["kind"] == "recovery" && e.value("after_batch", false)) ++after_batch;
  CHECK(after_batch >= 1);
  CHECK(on.devices.world().pile().pellets.empty());
  CHECK(on.devices.inserted_in_tubes() == 30);
  CHECK(on.controller.status().counters.failed_picks == 0);

  CellConfig off_config = on_config;
  off_config.picking.turned_after_batch = false;
  BinRun off(off_config, 30, 1);
  off.run();
  int off_after_batch = 0;
  for (const auto& e : off.recorder.events)
    if (e["kind"] == "recovery" && e.value("after_batch", false)) ++off_after_batch;
  CHECK(off_after_batch == 0);
  CHECK(off.devices.inserted_in_tubes() == 30);
  INFO("scans with the option " << on.controller.status().counters.scans << ", without "
                                << off.controller.status().counters.scans);
  CHECK(on.controller.status().counters.scans < off.controller.status().counters.scans);
}

// Whatever is left, the end is told right: bin_empty only with nothing in the bin, otherwise
// nothing_pickable with pellets there; counts equal the world's; no pick failed (a false
// pickable detection would have). Every pellet counted inserted is in a tube of the world and
// every pellet in a tube is counted: a release the tube does not take (jam, miss) is seen by the
// tube-mouth beam and counted lost at the tube (issue 6: seed 2 once jammed tube 0 unnoticed).
TEST_CASE("30-pellet demo bins end in the right state with exact counts", "[cell][bins]") {
  for (std::uint64_t seed : {1, 2, 4, 5}) {
    BinRun run(30, seed);
    run.run();
    INFO("seed " << seed << ", last cause " << run.controller.status().cause);
    const CellCounters c = run.controller.status().counters;
    const sim::CellWorld& world = run.devices.world();
    const int left = static_cast<int>(world.pile().pellets.size());
    int jammed = 0;
    for (int t = 0; t < world.tube_count(); ++t) jammed += world.tube(t).jammed_pellet.has_value();
    const int lost_at_tubes = static_cast<int>(world.lost_pellets().size()) + jammed;
    CHECK(run.recorder.entered("bin_empty") == (left == 0));
    CHECK(run.recorder.entered("nothing_pickable") == (left > 0));
    CHECK(c.failed_picks == 0);
    CHECK(c.inserted == run.devices.inserted_in_tubes());
    CHECK(c.lost_at_tube == lost_at_tubes);
    CHECK(c.dropped == 0);
    CHECK(c.inserted + c.lost_at_tube + left == 30);
    // Every controller tube fill equals the world's.
    const std::vector<TubeInfo> tubes = run.controller.tubes();
    for (int t = 0; t < world.tube_count(); ++t) {
      CHECK(tubes[static_cast<std::size_t>(t)].fill == static_cast<int>(world.tube(t).contents.size()));
      if (world.tube(t).jammed_pellet) CHECK(tubes[static_cast<std::size_t>(t)].mark == TubeMark::jammed);
    }
    // A pellet the tube did not take is jammed in the mouth (the beam stays interrupted) or lost
    // beside it; either way the tube is skipped from then on: at most one per tube.
    for (int t = 0; t < world.tube_count(); ++t) {
      if (tubes[static_cast<std::size_t>(t)].mark != TubeMark::jammed) CHECK(!world.tube(t).jammed_pellet);
    }
    CHECK(c.lost_at_tube <= world.tube_count());
  }
}

// Release error (world truth): the released pellet's centre from the tube axis, over the default
// bins. BINS_SEEDS="1 2 3 4 5" (default) test_cell_bins "[.measure_release]" prints max and mean.
TEST_CASE("measure the lateral release error over the default bins", "[.measure_release]") {
  std::vector<std::uint64_t> seeds = {1, 2, 3, 4, 5};
  if (const char* text = std::getenv("BINS_SEEDS")) {
    seeds.clear();
    for (char* end = nullptr; *text; text = end) {
      const unsigned long long seed = std::strtoull(text, &end, 10);
      if (end == text) break;
      seeds.push_back(seed);
    }
  }
  double max_all = 0, sum_all = 0;
  std::size_t n_all = 0;
  for (std::uint64_t seed : seeds) {
    BinRun run(30, seed);
    run.run();
    const std::vector<double>& offsets = run.devices.release_offsets_mm();
    double max_seed = 0, sum_seed = 0;
    for (double offset : offsets) {
      max_seed = std::max(max_seed, offset);
      sum_seed += offset;
    }
    max_all = std::max(max_all, max_seed);
    sum_all += sum_seed;
    n_all += offsets.size();
    std::printf("seed %llu: %zu releases, lateral max %.3f mm mean %.3f mm; inserted %d lost_at_tube %d in tubes %d\n",
                static_cast<unsigned long long>(seed), offsets.size(), max_seed,
                offsets.empty() ? 0.0 : sum_seed / static_cast<double>(offsets.size()),
                run.controller.status().counters.inserted, run.controller.status().counters.lost_at_tube,
                run.devices.inserted_in_tubes());
  }
  std::printf("all: %zu releases, lateral max %.3f mm mean %.3f mm\n", n_all, max_all,
              n_all ? sum_all / static_cast<double>(n_all) : 0.0);
}

// CELL_BINS="pellets seed p,p" runs one bin and prints its figures (measurements, not a test).
TEST_CASE("measure one bin given by CELL_BINS", "[.measure]") {
  const auto bin = cell_bins_spec("0");
  if (!bin) return;
  BinRun run(bin->pellets, bin->seed, bin->passes);
  run.run();
  const CellStatus s = run.controller.status();
  std::string batches;
  for (const auto& scan : run.recorder.of_kind("scan")) batches += std::to_string(scan["batch"].size()) + " ";
  std::cout << "pellets " << bin->pellets << " seed " << bin->seed << " passes " << bin->text << ": inserted " << s.counters.inserted
            << " scans " << s.counters.scans << " picks " << s.counters.picks_attempted << " failed "
            << s.counters.failed_picks << " in tubes " << run.devices.inserted_in_tubes() << " lost "
            << run.devices.world().lost_pellets().size() << " batches " << batches << "\n";
}

// Seeds 3 and 4 took 4 scans (7.5 picks per scan): pellets beside a batch pellet waited for a
// rescan although they rest on the floor by themselves, a standing one beside a lying one counted
// as lying on it, a neighbour over a top line blocked a pick the cup turned on the mantle takes.
// Now 2 scans each, every pellet in a tube (world truth), and no pick pushed any pellet (the
// world records every push; a pushed pellet is picked at a stale pose, seed 5 once released one
// 1.05 mm off the tube axis into a jam).
TEST_CASE("30-pellet seeds 3 and 4 are emptied in 2 scans without pushing a pellet", "[cell][bins]") {
  for (std::uint64_t seed : {3, 4}) {
    BinRun run(30, seed);
    run.run();
    INFO("seed " << seed << ", last cause " << run.controller.status().cause);
    CHECK(run.devices.world().pile().pellets.empty());
    CHECK(run.devices.inserted_in_tubes() == 30);
    CHECK(run.controller.status().counters.scans == 2);
    CHECK(run.devices.count(sim::WorldEventKind::nudged) == 0);
  }
  // Seed 5's cluster stays (nothing_pickable), but nothing is pushed on the way. Its two lying
  // pellets end to end (world ids 14 and 29, 4.9 mm apart across) were guesses in every scan and
  // stayed; the detector places them now and both are picked in the first batch (21 -> 23 of 30).
  BinRun five(30, 5);
  five.run();
  CHECK(five.recorder.entered("nothing_pickable"));
  CHECK(five.devices.count(sim::WorldEventKind::nudged) == 0);
  CHECK(five.controller.status().counters.lost_at_tube == 0);
  for (const auto& p : five.devices.world().pile().pellets) CHECK((p.id != 14 && p.id != 29));
}
