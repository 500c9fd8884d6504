// The tube-mouth light barrier in the release step, against the world's truth: a tube the world
// jams on purpose, and a release beside the mouth, are both noticed (the pellet is lost at the
// tube, not counted inserted), the tube is marked jammed and skipped, across a restart too, until
// the operator marks it ok.
#include <catch2/catch.hpp>
#include <optional>

#include "harness.h"
#include "world_devices.h"

using namespace pelletcell;
using namespace pelletcell::cell;
using namespace pelletcell::cell::testing;

namespace {

int world_in_tube(const sim::CellWorld& world, int tube) {
  return static_cast<int>(world.tube(tube).contents.size());
}

std::vector<JournalRecord> of_kind(const std::vector<JournalRecord>& records, RecordKind kind) {
  std::vector<JournalRecord> out;
  for (const JournalRecord& r : records)
    if (r.kind == kind) out.push_back(r);
  return out;
}

}  // namespace

TEST_CASE("a tube the world jams is marked jammed, the pellet counted lost at it, the next tube used",
          "[cell][tube_jam]") {
  const CellConfig config = sim_cell_config();
  WorldCellDevices devices(config, small_pile(config, 10, 3), 11);
  devices.world().inject_jam(0);  // the first pellet into tube 0 sticks in its mouth
  MemoryJournalStore store;
  Recorder recorder;
  CellController controller(config, devices, store, recorder);
  recorder.controller = &controller;
  REQUIRE(controller.command("start").empty());
  controller.run();

  const sim::CellWorld& world = devices.world();
  REQUIRE(world.tube(0).jammed_pellet.has_value());
  CHECK(world_in_tube(world, 0) == 0);
  const CellStatus status = controller.status();
  INFO("last cause: " << status.cause);
  CHECK(recorder.entered("bin_empty"));
  CHECK(world.pile().pellets.empty());
  CHECK(status.counters.lost_at_tube == 1);
  CHECK(status.counters.inserted == 9);
  CHECK(status.counters.inserted == devices.inserted_in_tubes());
  CHECK(world_in_tube(world, 1) == 9);  // everything after the jam went to the next tube
  CHECK(status.tube_fill[0] == 0);
  CHECK(status.tube_fill[1] == 9);
  CHECK(controller.tubes()[0].mark == TubeMark::jammed);
  CHECK(controller.tubes()[1].mark == TubeMark::ok);

  // Journal: lost_at_tube, then the mark with its cause; events and the cause name the jam.
  const std::vector<JournalRecord> records = store.load_records();
  const auto lost = of_kind(records, RecordKind::lost_at_tube);
  REQUIRE(lost.size() == 1);
  CHECK(lost[0].tube == 0);
  CHECK_THAT(lost[0].why, Catch::Contains("still interrupted") && Catch::Contains("stuck in the mouth"));
  const auto marks = of_kind(records, RecordKind::tube_mark);
  REQUIRE(marks.size() == 1);
  CHECK(marks[0].seq == lost[0].seq + 1);
  CHECK(marks[0].why == "jammed");
  CHECK(marks[0].cause == lost[0].why);
  const auto tube_events = recorder.of_kind("tube");
  REQUIRE(tube_events.size() == 1);
  CHECK(tube_events[0]["mark"] == "jammed");
  CHECK(recorder.of_kind("lost_at_tube").size() == 1);
  CHECK(recorder.of_kind("insert").size() == 9);

  SECTION("the mark outlives a restart until the operator marks the tube ok") {
    Recorder again;
    CellController restarted(config, devices, store, again);
    again.controller = &restarted;
    std::optional<TubeMark> recovered_mark;
    int recovered_lost = -1;
    again.on_event_hook = [&](const nlohmann::json& j) {
      if (j["kind"] == "state" && j["cause"].get<std::string>().rfind("recovered", 0) == 0) {
        recovered_mark = restarted.tubes()[0].mark;
        recovered_lost = restarted.status().counters.lost_at_tube;
      }
      return false;
    };
    REQUIRE(restarted.mark_tube(0, TubeMark::ok).empty());
    REQUIRE(restarted.command("shutdown").empty());
    restarted.run();  // recovers the journal, applies the queued mark, then shuts down
    REQUIRE(recovered_mark.has_value());
    CHECK(*recovered_mark == TubeMark::jammed);
    CHECK(recovered_lost == 1);
    CHECK(restarted.tubes()[0].mark == TubeMark::ok);
    CHECK(restarted.status().counters.lost_at_tube == 1);
  }
}

TEST_CASE("a release beside the mouth is seen (no pass) and not counted inserted", "[cell][tube_jam]") {
  const CellConfig world_config = sim_cell_config();
  // The controller believes tube 0 is 15 mm further in +x than the rack has it: its first release
  // misses every mouth and falls beside the rack (the world's truth: lost).
  CellConfig config = world_config;
  config.tubes.mouths_base_mm[0].x() += 15;
  WorldCellDevices devices(world_config, small_pile(world_config, 10, 3), 11);
  MemoryJournalStore store;
  Recorder recorder;
  CellController controller(config, devices, store, recorder);
  recorder.controller = &controller;
  REQUIRE(controller.command("start").empty());
  controller.run();

  const sim::CellWorld& world = devices.world();
  REQUIRE(world.lost_pellets().size() == 1);
  CHECK_FALSE(world.tube(0).jammed_pellet.has_value());
  const CellStatus status = controller.status();
  CHECK(status.counters.lost_at_tube == 1);
  CHECK(status.counters.inserted == devices.inserted_in_tubes());
  CHECK(status.counters.inserted == 9);
  CHECK(controller.tubes()[0].mark == TubeMark::jammed);
  const auto lost = of_kind(store.load_records(), RecordKind::lost_at_tube);
  REQUIRE(lost.size() == 1);
  CHECK_THAT(lost[0].why, Catch::Contains("no pellet passed the mouth beam"));
}

TEST_CASE("without mouth sensors a release counts as inserted when the part leaves the cup", "[cell][tube_jam]") {
  CellConfig config = sim_cell_config();
  config.gripper.input_tube_mouth.clear();
  WorldCellDevices devices(config, small_pile(config, 10, 3), 11);
  devices.world().inject_jam(0);
  MemoryJournalStore store;
  Recorder recorder;
  CellController controller(config, devices, store, recorder);
  recorder.controller = &controller;
  recorder.stop_at.insert("picking");  // one pellet is enough
  REQUIRE(controller.command("start").empty());
  int inserts = 0;
  recorder.on_event_hook = [&](const nlohmann::json& j) {
    if (j["kind"] == "insert" && ++inserts == 1) controller.command("shutdown");
    return j["kind"] == "state" && j["to"] == "picking";  // keep going past the first pick
  };
  controller.run();
  // The known gap this sensor closes: counted, but the world has it stuck in the mouth.
  CHECK(controller.status().counters.inserted == 1);
  CHECK(controller.status().counters.lost_at_tube == 0);
  CHECK(world_in_tube(devices.world(), 0) == 0);
  CHECK(devices.world().tube(0).jammed_pellet.has_value());
}
