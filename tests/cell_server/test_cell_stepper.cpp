#include <catch2/catch.hpp>
#include <algorithm>
#include <nlohmann/json.hpp>

#include "stepper_script.h"

using namespace pelletcell;
using namespace pelletcell::sim;
using namespace pelletcell::sim::testing;

namespace {

// Pick the standing pellet 1, carry it over tube 2 (mouth 700, -12, 180) and let go there.
void pick_and_insert(StepperScript& s) {
  s.cup = cup_at({480, 0, 150});
  s.step(s.cup, false);
  s.move(cup_at({480, 0, 116}), 200, false);
  s.hold(100, true);
  s.move(cup_at({480, 0, 200}), 200, true);
  s.move(cup_at({700, -12, 201}), 600, true);
  s.hold(40, false);
}

std::vector<FaultSpec> faults(const std::string& script) { return parse_fault_script(script, "test"); }

}  // namespace

TEST_CASE("stepper: the flange pose times T_flange_tcp reaches the world; a pick ends in the tube", "[cell_server][stepper]") {
  const CellConfig config = sim_cell_config();
  CellStepper stepper(test_pile(), config, 7, {});
  StepperScript s(stepper, config);
  pick_and_insert(s);
  CHECK(stepper.world().tube(2).contents == std::vector<int>{1});
  CHECK(stepper.event_count(WorldEventKind::sealed) == 1);
  CHECK(stepper.event_count(WorldEventKind::inserted) == 1);
  const auto truth = nlohmann::json::parse(stepper.truth_json());
  CHECK(truth["pellets_initial"] == 2);
  CHECK(truth["in_bin"] == 1);
  CHECK(truth["held"].is_null());
  CHECK(truth["tubes"][2] == nlohmann::json::array({1}));
  CHECK(truth["tubes"].size() == config.tubes.mouths_base_mm.size());
  CHECK(truth["jammed"].empty());
  CHECK(truth["events"]["inserted"] == 1);
  CHECK(truth["events"]["picked"] == 1);
  // The inputs answered each step are the world's: vacuum ok only while sealed and evacuated.
  bool saw_ok = false;
  for (const StepOutcome& o : s.outcomes) {
    CHECK(o.accepted);
    if (o.inputs.vacuum_ok) {
      saw_ok = true;
      CHECK(o.inputs.vacuum_mbar >= config.gripper.vacuum_ok_mbar);
    }
  }
  CHECK(saw_ok);
  CHECK_FALSE(s.outcomes.back().inputs.vacuum_ok);
}

TEST_CASE("stepper: same pile, seed, faults and steps give the same world; another seed does not", "[cell_server][stepper]") {
  const CellConfig config = sim_cell_config();
  // A leak right after the pick drops the pellet back into the bin, where the seed scatters it.
  const auto run = [&](std::uint64_t seed) {
    CellStepper stepper(test_pile(), config, seed, faults("on picked 1 leak\n"));
    StepperScript s(stepper, config);
    pick_and_insert(s);
    REQUIRE(stepper.event_count(WorldEventKind::fell_back) == 1);
    return std::make_pair(stepper.world().snapshot_json(), stepper.truth_json());
  };
  const auto a = run(11), b = run(11), c = run(12);
  CHECK(a.first == b.first);
  CHECK(a.second == b.second);
  CHECK(a.first != c.first);
}

TEST_CASE("stepper: faults fall due once, at their time or with the N-th event", "[cell_server][stepper]") {
  const CellConfig config = sim_cell_config();
  CellStepper stepper(test_pile(), config, 7,
                      faults("at 0.1 rsi_silence 100\non sealed 2 modbus_down 50\non picked 1 scanner_gap 5\n"));
  StepperScript s(stepper, config);
  std::vector<std::pair<std::int64_t, FaultKind>> device;
  const auto collect = [&] {
    for (const StepOutcome& o : s.outcomes)
      for (const FaultSpec& f : o.device_faults) device.emplace_back(0, f.kind);
    s.outcomes.clear();
  };
  s.cup = cup_at({480, 0, 150});
  s.hold(98, false);
  collect();
  CHECK(device.empty());  // t = 98 ms
  s.hold(4, false);
  collect();
  REQUIRE(device.size() == 1);
  CHECK(device[0].second == FaultKind::rsi_silence);
  pick_and_insert(s);  // one seal, one pick
  collect();
  REQUIRE(device.size() == 2);
  CHECK(device[1].second == FaultKind::scanner_gap);
  CHECK(stepper.faults_applied() == 2);  // modbus_down waits for a second seal
  s.move(cup_at({520, 0, 150}), 200, false);
  s.move(cup_at({520, 0, 112}), 200, false);  // pellet 2's mantle top
  s.hold(100, true);
  collect();
  REQUIRE(stepper.event_count(WorldEventKind::sealed) == 2);
  REQUIRE(device.size() == 3);
  CHECK(device[2].second == FaultKind::modbus_down);
  s.hold(500, true);
  collect();
  CHECK(device.size() == 3);
}

TEST_CASE("stepper: the scanner sees the pile and the pellet on the cup", "[cell_server][stepper]") {
  const CellConfig config = sim_cell_config();
  CellStepper stepper(test_pile(), config, 7, {});
  StepperScript s(stepper, config);
  CHECK(stepper.scan_world().pellets.size() == 2);
  s.cup = cup_at({480, 0, 150});
  s.step(s.cup, false);
  s.move(cup_at({480, 0, 116}), 200, false);
  s.hold(100, true);
  s.move(cup_at({480, 0, 200}), 200, true);
  REQUIRE(stepper.world().held_pellet() == 1);
  CHECK(std::any_of(s.outcomes.begin(), s.outcomes.end(), [](const StepOutcome& o) { return o.pile_changed; }));
  const ScanWorld scan = stepper.scan_world();
  REQUIRE(scan.pellets.size() == 2);  // pellet 2 in the bin + pellet 1 on the cup
  CHECK(scan.pellets.back().center_mm == stepper.world().held_pose()->center_mm);
  // Sealed within the 1 mm position tolerance above the cap (z 116): the centre hangs 8 mm below the cup.
  CHECK(scan.pellets.back().center_mm.z() == Approx(192).margin(1.0));
  CHECK(scan.bin.x_min_mm == config.bin.x_min_mm);
}

TEST_CASE("stepper: a non-rigid flange pose is refused and counted, the world unchanged", "[cell_server][stepper]") {
  const CellConfig config = sim_cell_config();
  CellStepper stepper(test_pile(), config, 7, {});
  Eigen::Isometry3d bad = Eigen::Isometry3d::Identity();
  bad.linear() *= 2;
  const std::string before = stepper.world().snapshot_json();
  CHECK_FALSE(stepper.step(2'000'000, bad, true, false).accepted);
  CHECK(stepper.rejected_steps() == 1);
  CHECK(stepper.world().snapshot_json() == before);
}

TEST_CASE("stepper: a scripted slip drops the pellet just picked; a leak keeps a sealed cup below vacuum ok",
          "[cell_server][stepper]") {
  const CellConfig config = sim_cell_config();
  {
    CellStepper stepper(test_pile(), config, 7, faults("on picked 1 slip\n"));
    StepperScript s(stepper, config);
    pick_and_insert(s);
    CHECK(stepper.event_count(WorldEventKind::slipped) == 1);
    CHECK(stepper.event_count(WorldEventKind::inserted) == 0);
    CHECK(stepper.world().tube(2).contents.empty());
    CHECK(stepper.event_count(WorldEventKind::fell_back) + stepper.event_count(WorldEventKind::lost) == 1);
  }
  {
    CellStepper stepper(test_pile(), config, 7, faults("at 0 leak 150\n"));
    StepperScript s(stepper, config);
    pick_and_insert(s);
    CHECK(stepper.event_count(WorldEventKind::leak_started) == 1);
    CHECK(stepper.event_count(WorldEventKind::picked) == 0);  // 150 mbar < the 200 mbar hold
    for (const StepOutcome& o : s.outcomes) {
      CHECK_FALSE(o.inputs.vacuum_ok);
      CHECK(o.inputs.vacuum_mbar <= 150 + 1e-9);
    }
  }
}
