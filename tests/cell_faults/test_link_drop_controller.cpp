// The controller with a gripper link that drops while a part is on the cup (virtual time, the
// simulated world): a reading without the link is not "the part is gone". Found by
// test_fault_modbus_down: before the fix a Modbus outage during a transfer was journalled as a
// drop (counted) while the coupler kept the part on the cup; the next check then faulted on "a
// part the journal does not know".
#include <catch2/catch.hpp>
#include <optional>

#include "core/cell/journal.h"
#include "tests/cell/harness.h"
#include "tests/cell/world_devices.h"

using namespace pelletcell;
using namespace pelletcell::cell;
using namespace pelletcell::cell::testing;

namespace {

// The world fake whose gripper reading goes dark for a while (the driver's link down): the
// coupler, i.e. the world, keeps the vacuum valve as it is meanwhile.
class DroppingLinkDevices : public WorldCellDevices {
 public:
  using WorldCellDevices::WorldCellDevices;
  GripperReading gripper() override {
    if (down_from_ns_ && now_ns() >= *down_from_ns_ && now_ns() < *down_from_ns_ + down_ns_) {
      ++dark_readings;
      return {};
    }
    return WorldCellDevices::gripper();
  }
  void link_down_for(double ms) {
    down_from_ns_ = now_ns();
    down_ns_ = static_cast<std::int64_t>(ms * 1e6);
  }
  int dark_readings = 0;

 private:
  std::optional<std::int64_t> down_from_ns_;
  std::int64_t down_ns_ = 0;
};

struct LinkDropRun {
  CellConfig config = sim_cell_config();
  DroppingLinkDevices devices;
  MemoryJournalStore store;
  Recorder recorder;
  CellController controller;
  explicit LinkDropRun(double outage_ms) : devices(config, small_pile(config, 4, 5), 11), controller(config, devices, store, recorder) {
    recorder.controller = &controller;
    // At the first successful pick (the cup sealed, about to lift) the link goes down.
    recorder.on_event_hook = [this, outage_ms, done = false](const nlohmann::json& e) mutable {
      if (!done && e["kind"] == "pick" && e["ok"] == true) {
        done = true;
        devices.link_down_for(outage_ms);
      }
      return false;
    };
  }
  int records(RecordKind kind) const {
    int n = 0;
    for (const JournalRecord& r : store.records_) n += r.kind == kind;
    return n;
  }
};

}  // namespace

TEST_CASE("a gripper link down for 1 s while holding: no drop, the part goes into its tube", "[cell][faults][link]") {
  LinkDropRun run(1000);
  const auto outage_hook = run.recorder.on_event_hook;
  // The pellet that met the outage is the first insert; the rest of the bin is other tests' business.
  run.recorder.on_event_hook = [&](const nlohmann::json& e) {
    outage_hook(e);
    if (e["kind"] == "insert") run.controller.command("shutdown");
    return false;
  };
  REQUIRE(run.controller.command("start").empty());
  run.controller.run();
  CHECK(run.devices.dark_readings > 0);  // the controller did meet the outage
  INFO("fault: " << run.controller.status().fault);
  CHECK_FALSE(run.recorder.entered("faulted"));
  CHECK(run.records(RecordKind::dropped) == 0);
  const CellStatus s = run.controller.status();
  CHECK(s.counters.dropped == 0);
  CHECK(s.counters.inserted == 1);
  CHECK(run.devices.inserted_in_tubes() == 1);
  CHECK_FALSE(run.devices.world().held_pellet().has_value());
  CHECK(run.devices.world().lost_pellets().empty());
}

TEST_CASE("a gripper link that stays down while holding: fault, vacuum kept, nothing counted", "[cell][faults][link]") {
  LinkDropRun run(600000);
  REQUIRE(run.controller.command("start").empty());
  run.controller.run();
  REQUIRE(run.recorder.entered("faulted"));
  const CellStatus s = run.controller.status();
  CHECK_THAT(s.fault, Catch::Contains("cannot tell whether the part is still on the cup"));
  CHECK(run.records(RecordKind::dropped) == 0);
  CHECK(s.counters.dropped == 0);
  CHECK(run.devices.vacuum_on());                          // the safe state keeps the vacuum
  CHECK(run.devices.world().held_pellet().has_value());    // and the part on the cup
  CHECK(run.devices.stops > 0);                            // motion stopped
}
