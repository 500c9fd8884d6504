// Faults and operator interventions on small simulated bins: a failed pick retried on another
// point, a leak in transfer, a device fault with a part on the cup, pause/resume, stop, tubes full.
#include <catch2/catch.hpp>
#include <thread>

#include "harness.h"
#include "world_devices.h"

using namespace pelletcell;
using namespace pelletcell::cell;
using namespace pelletcell::cell::testing;

namespace {

struct Run {
  CellConfig config = sim_cell_config();
  WorldCellDevices devices;
  MemoryJournalStore store;
  Recorder recorder;
  CellController controller;
  explicit Run(int pellets, std::uint64_t seed = 5, const CellConfig* controller_config = nullptr)
      : devices(config, small_pile(config, pellets, seed), 11),
        controller(controller_config ? *controller_config : config, devices, store, recorder) {
    recorder.controller = &controller;
  }
  void start_and_run() {
    REQUIRE(controller.command("start").empty());
    controller.run();
  }
  int records(RecordKind kind) const {
    int n = 0;
    for (const JournalRecord& r : store.records_) n += r.kind == kind;
    return n;
  }
  // Every pellet is in the bin, in a tube or lost, and the controller's counts agree with the world.
  void check_accounted(int pellets) {
    sim::CellWorld& world = devices.world();
    const CellStatus s = controller.status();
    CHECK(static_cast<int>(world.pile().pellets.size()) + devices.inserted_in_tubes() +
              static_cast<int>(world.lost_pellets().size()) + (world.held_pellet() ? 1 : 0) ==
          pellets);
    CHECK(s.counters.inserted == devices.inserted_in_tubes());
    CHECK(s.counters.picks_ok == s.counters.inserted + s.counters.dropped);
    CHECK(s.counters.picks_attempted == s.counters.picks_ok + s.counters.failed_picks);
    CHECK(records(RecordKind::inserted) == s.counters.inserted);
  }
};

// A command from an observer hook that must be accepted; if refused the run is shut down so the
// test fails instead of waiting forever.
void must_accept(CellController& controller, const char* command) {
  const std::string reply = controller.command(command);
  CHECK(reply.empty());
  if (!reply.empty()) controller.command("shutdown");
}

}  // namespace

TEST_CASE("a failed pick is retried on another point of the same face", "[cell][faults]") {
  Run run(4);
  run.devices.world().inject_leak(run.devices.now_ns());  // no vacuum-ok until cleared
  run.recorder.on_event_hook = [&](const nlohmann::json& e) {
    if (e["kind"] == "pick" && e["ok"] == false) run.devices.world().clear_faults();
    return false;
  };
  run.start_and_run();
  CHECK(run.recorder.entered("bin_empty"));
  run.check_accounted(4);
  CHECK(run.devices.inserted_in_tubes() == 4);
  const auto& r = run.store.records_;
  REQUIRE(r.size() > 4);
  // The first pick: attempt 1 failed, attempt 2 on the same pellet at another point succeeded.
  std::vector<JournalRecord> begins;
  for (const JournalRecord& x : r)
    if (x.kind == RecordKind::pick_begin) begins.push_back(x);
  REQUIRE(begins.size() >= 2);
  CHECK(begins[0].attempt == 1);
  CHECK(begins[1].attempt == 2);
  CHECK(begins[1].pellet == begins[0].pellet);
  CHECK((begins[1].point_mm - begins[0].point_mm).norm() == Approx(run.config.picking.retry_shift_mm));
  CHECK(run.records(RecordKind::pick_failed) == 1);
  CHECK(run.controller.status().counters.failed_picks == 1);
}

TEST_CASE("every attempt failing gives up on that pellet and rescans", "[cell][faults]") {
  Run run(3);
  run.devices.world().inject_leak(run.devices.now_ns());
  int failures = 0;
  run.recorder.on_event_hook = [&](const nlohmann::json& e) {
    if (e["kind"] == "pick" && e["ok"] == false && ++failures == run.config.picking.max_attempts)
      run.devices.world().clear_faults();
    return false;
  };
  run.start_and_run();
  CHECK(failures == run.config.picking.max_attempts);
  const auto& r = run.store.records_;
  // scan, then max_attempts x (pick_begin, pick_failed), then the next scan.
  REQUIRE(r.size() > static_cast<std::size_t>(2 * run.config.picking.max_attempts + 1));
  CHECK(r[0].kind == RecordKind::scan);
  CHECK(r[static_cast<std::size_t>(2 * run.config.picking.max_attempts + 1)].kind == RecordKind::scan);
  CHECK(run.recorder.entered("bin_empty"));
  run.check_accounted(3);
}

TEST_CASE("a part lost in transfer is journalled as dropped, counted, and the cycle goes on", "[cell][faults]") {
  Run run(4);
  bool leaked = false;
  run.recorder.on_event_hook = [&](const nlohmann::json& e) {
    if (!leaked && e["kind"] == "state" && e["to"] == "transfer") {
      run.devices.world().inject_leak(run.devices.now_ns());
      leaked = true;
    }
    if (e["kind"] == "drop") run.devices.world().clear_faults();
    return false;
  };
  run.start_and_run();
  REQUIRE(leaked);
  CHECK(run.records(RecordKind::dropped) == 1);
  CHECK(run.controller.status().counters.dropped == 1);
  CHECK(run.recorder.of_kind("drop").size() == 1);
  CHECK(run.devices.count(sim::WorldEventKind::fell_back) + run.devices.count(sim::WorldEventKind::lost) == 1);
  CHECK(run.recorder.entered("bin_empty"));
  run.check_accounted(4);
  CHECK(run.devices.inserted_in_tubes() == 4 - static_cast<int>(run.devices.world().lost_pellets().size()));
}

TEST_CASE("a device fault while holding: faulted, motion stopped, vacuum kept; reset resumes", "[cell][faults]") {
  Run run(3);
  bool failed = false, checked = false;
  run.recorder.on_event_hook = [&](const nlohmann::json& e) {
    if (!failed && e["kind"] == "state" && e["to"] == "transfer") {
      run.devices.fail_on_move = run.devices.moves + 1;
      failed = true;
    }
    if (e["kind"] == "state" && e["to"] == "faulted") {
      CHECK_THAT(e["cause"].get<std::string>(), Catch::Contains("simulated link loss"));
      CHECK(run.devices.stops >= 1);
      CHECK(run.devices.vacuum_on());
      CHECK(run.devices.world().held_pellet().has_value());
      CHECK(run.controller.command("start") == "faulted (" + e["cause"].get<std::string>() + "): reset first");
      must_accept(run.controller, "reset");
      checked = true;
      return true;
    }
    return false;
  };
  run.start_and_run();
  CHECK(checked);
  CHECK(run.recorder.entered("bin_empty"));
  CHECK(run.devices.inserted_in_tubes() == 3);
  run.check_accounted(3);
  CHECK(run.records(RecordKind::picked) == 3);  // the held part was not picked again
}

TEST_CASE("a dead gripper at the start faults without moving; reset fails until it answers", "[cell][faults]") {
  Run run(2);
  run.devices.gripper_connected = false;
  int faults = 0;
  run.recorder.on_event_hook = [&](const nlohmann::json& e) {
    if (e["kind"] == "state" && e["to"] == "faulted") {
      if (++faults == 2) run.devices.gripper_connected = true;
      if (faults > 3) run.controller.command("shutdown");
      must_accept(run.controller, "reset");
      return true;
    }
    return false;
  };
  run.start_and_run();
  CHECK(faults == 2);
  CHECK(run.recorder.entered("bin_empty"));
  CHECK(run.devices.inserted_in_tubes() == 2);
}

TEST_CASE("pause holds at a step boundary, resume continues", "[cell][operator]") {
  Run run(2);
  std::thread resumer;
  std::string resume_reply = "not sent";
  bool paused_seen = false;
  run.recorder.on_event_hook = [&](const nlohmann::json& e) {
    if (e["kind"] == "state" && e["to"] == "picking" && !paused_seen) CHECK(run.controller.command("pause").empty());
    if (e["kind"] == "state" && e["to"] == "paused") {
      paused_seen = true;
      CHECK(run.controller.command("start") == "busy: paused");
      resumer = std::thread([&] { resume_reply = run.controller.command("resume"); });
    }
    return false;
  };
  run.start_and_run();
  if (resumer.joinable()) resumer.join();
  CHECK(paused_seen);
  CHECK(resume_reply.empty());
  CHECK(run.recorder.entered("bin_empty"));
  CHECK(run.devices.inserted_in_tubes() == 2);
}

TEST_CASE("stop with a part on the cup goes idle holding it; start inserts it first", "[cell][operator]") {
  Run run(2);
  bool stopped = false;
  run.recorder.on_event_hook = [&](const nlohmann::json& e) {
    if (!stopped && e["kind"] == "state" && e["to"] == "transfer") {
      CHECK(run.controller.command("stop").empty());
      stopped = true;
    }
    if (e["kind"] == "state" && e["to"] == "idle" && e["cause"] == "operator stop") {
      CHECK(run.devices.vacuum_on());
      CHECK(run.devices.world().held_pellet().has_value());
      must_accept(run.controller, "start");
      return true;
    }
    return false;
  };
  run.start_and_run();
  CHECK(run.recorder.entered("stopping"));
  CHECK(run.recorder.entered("bin_empty"));
  CHECK(run.devices.inserted_in_tubes() == 2);
  run.check_accounted(2);
}

TEST_CASE("full and marked tubes are skipped; all full asks the operator", "[cell][tubes]") {
  CellConfig small = sim_cell_config();
  small.tubes.capacity = 1;  // the controller's tubes take one each; the world's take 20
  Run run(8, 5, &small);
  REQUIRE(run.controller.mark_tube(1, TubeMark::jammed).empty());
  CHECK_FALSE(run.controller.mark_tube(9, TubeMark::full).empty());
  bool emptied = false;
  run.recorder.on_event_hook = [&](const nlohmann::json& e) {
    if (e["kind"] == "state" && e["to"] == "tubes_full" && !emptied) {
      CHECK(run.controller.status().counters.inserted == 5);  // six tubes, one marked jammed
      CHECK(run.controller.mark_tube(0, TubeMark::ok, true).empty());
      must_accept(run.controller, "start");
      emptied = true;
      return true;
    }
    return false;
  };
  run.start_and_run();
  CHECK(emptied);
  CHECK(run.devices.world().tube(1).contents.empty());
  CHECK(run.devices.world().tube(0).contents.size() >= 2);
  const auto tubes = run.controller.tubes();
  CHECK(tubes[1].mark == TubeMark::jammed);
}
