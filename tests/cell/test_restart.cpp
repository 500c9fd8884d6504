// Restart from a journal cut at every record boundary of a run: the process "dies" when it is
// about to write record k+1 (the world stays as the robot left it, a part may be on the cup), a
// new controller starts from the k records on the same cell and empties the bin. Whatever k, the
// counts equal the world's truth: no pellet counted twice, none forgotten.
#include <catch2/catch.hpp>

#include "harness.h"
#include "world_devices.h"

using namespace pelletcell;
using namespace pelletcell::cell;
using namespace pelletcell::cell::testing;

namespace {

constexpr int kPellets = 3;
constexpr std::uint64_t kPileSeed = 5;

struct Outcome {
  CellStatus status;
  int world_inserted = 0;
  int world_lost = 0;
  int world_in_bin = 0;
  bool world_holding = false;
  std::size_t records = 0;
  bool bin_empty = false;
  std::vector<int> world_tube_sizes;
};

Outcome run_with_crash(const CellConfig& config, const sim::Scene& pile, std::shared_ptr<ScanCache> cache,
                       std::optional<std::size_t> crash_after) {
  WorldCellDevices devices(config, pile, 11, std::move(cache));
  MemoryJournalStore store;
  if (crash_after) {
    store.crash_after = crash_after;
    Recorder first;
    CellController dying(config, devices, store, first);
    first.controller = &dying;
    REQUIRE(dying.command("start").empty());
    CHECK_THROWS_AS(dying.run(), JournalCrash);
    store.crash_after.reset();
  }
  Recorder recorder;
  CellController controller(config, devices, store, recorder);
  recorder.controller = &controller;
  REQUIRE(controller.command("start").empty());
  controller.run();
  Outcome out;
  out.status = controller.status();
  out.world_inserted = devices.inserted_in_tubes();
  out.world_lost = static_cast<int>(devices.world().lost_pellets().size());
  out.world_in_bin = static_cast<int>(devices.world().pile().pellets.size());
  out.world_holding = devices.world().held_pellet().has_value();
  out.records = store.records_.size();
  out.bin_empty = recorder.entered("bin_empty");
  for (int t = 0; t < devices.world().tube_count(); ++t)
    out.world_tube_sizes.push_back(static_cast<int>(devices.world().tube(t).contents.size()));
  return out;
}

}  // namespace

TEST_CASE("restart from a journal cut at every record boundary gives exact counts", "[cell][restart]") {
  const CellConfig config = sim_cell_config();
  const sim::Scene pile = small_pile(config, kPellets, kPileSeed);
  auto cache = std::make_shared<ScanCache>();
  const Outcome reference = run_with_crash(config, pile, cache, std::nullopt);
  REQUIRE(reference.bin_empty);
  REQUIRE(reference.world_inserted == kPellets);
  REQUIRE(reference.records > 4);

  for (std::size_t cut = 0; cut < reference.records; ++cut) {
    INFO("journal cut after " << cut << " of " << reference.records << " records");
    const Outcome o = run_with_crash(config, pile, cache, cut);
    CHECK(o.bin_empty);
    CHECK_FALSE(o.world_holding);
    CHECK(o.world_in_bin == 0);
    CHECK(o.world_lost == 0);
    CHECK(o.world_inserted == kPellets);
    CHECK(o.status.counters.inserted == kPellets);  // never double, never lost
    CHECK(o.status.counters.picks_ok == o.status.counters.inserted + o.status.counters.dropped);
    CHECK(o.status.counters.picks_attempted == o.status.counters.picks_ok + o.status.counters.failed_picks);
    for (std::size_t t = 0; t < o.world_tube_sizes.size(); ++t) {
      CHECK(o.status.tube_fill[t] == o.world_tube_sizes[t]);
    }
  }
  WARN("scan cache: " << cache->hits << " hits, " << cache->misses << " misses");
}
