#include <catch2/catch.hpp>
#include <cmath>

#include "core/common/error.h"
#include "sim_hal/cell/contact.h"
#include "sim_hal/cell/tube_fit.h"
#include "world_fixture.h"

using namespace pelletcell;
using namespace pelletcell::sim;
using namespace pelletcell::sim::testing;

TEST_CASE("scripted pick: sealed cap gives vacuum ok, lift holds, aligned tube takes it", "[sim_cell][world]") {
  CellWorld world(test_pile(), test_config(), CellWorldOptions{}, 7);
  Script s{world};
  s.start(cup_at({480, 0, 150}));
  s.move(cup_at({480, 0, 116}), 200, false);
  CHECK_FALSE(world.vacuum_ok());
  REQUIRE(world.sealed_pellet() == 1);  // cup on the face, valve still closed

  const std::int64_t valve_open_ns = s.t_ns;
  std::int64_t ok_after_ns = -1;
  for (int i = 0; i < 50 && ok_after_ns < 0; ++i) {
    s.hold(4, true);
    if (world.vacuum_ok()) ok_after_ns = s.t_ns - valve_open_ns;
  }
  REQUIRE(ok_after_ns > 0);
  // 600 of 800 mbar with tau 30 ms: 30 ln 4 = 41.6 ms, seen at the next 4 ms cycle.
  CHECK(ok_after_ns >= 40'000'000);
  CHECK(ok_after_ns <= 48'000'000);
  CHECK(world.part_present());

  s.move(cup_at({480, 0, 200}), 200, true);
  REQUIRE(world.held_pellet() == 1);
  CHECK(world.pellets_in_bin() == 1);
  REQUIRE(world.pile_solids().size() == 1);
  CHECK(world.pile_solids()[0].center_mm == Eigen::Vector3d(520, 0, 106));  // pellet 2 only
  CHECK_FALSE(in_pile(world.pile(), 1));
  CHECK(world.held_pose()->center_mm.isApprox(Eigen::Vector3d(480, 0, 192), 1e-9));
  CHECK(world.vacuum_ok());

  // Over tube 2 (mouth 700, -12, 180): the pellet's bottom 5 mm above the mouth.
  s.move(cup_at({700, -12, 201}), 600, true);
  CHECK(world.held_pose()->center_mm.isApprox(Eigen::Vector3d(700, -12, 193), 1e-9));
  s.hold(40, false);
  CHECK_FALSE(world.held_pellet());
  CHECK_FALSE(world.vacuum_ok());
  CHECK(world.tube(2).contents == std::vector<int>{1});
  for (int k : {0, 1, 3, 4}) CHECK(world.tube(k).contents.empty());

  const auto events = world.drain_events();
  CHECK(events_of(events, WorldEventKind::sealed).size() == 1);
  CHECK(events_of(events, WorldEventKind::picked).size() == 1);
  const auto inserted = events_of(events, WorldEventKind::inserted);
  REQUIRE(inserted.size() == 1);
  CHECK(inserted[0].pellet == 1);
  CHECK(inserted[0].tube == 2);
  CHECK(events_of(events, WorldEventKind::nudged).empty());
  CHECK(world.drain_events().empty());
}

TEST_CASE("a cup sealed short of the face carries the part at contact, not where it lay", "[sim_cell][world]") {
  CellWorld world(test_pile(), test_config(), CellWorldOptions{}, 7);
  Script s{world};
  s.start(cup_at({480, 0, 150}));
  s.move(cup_at({480, 0, 116.8}), 200, false);  // 0.8 mm above the cap: inside the 1 mm tolerance
  REQUIRE(world.sealed_pellet() == 1);
  for (int i = 0; i < 20; ++i) s.hold(4, true);
  REQUIRE(world.vacuum_ok());
  s.move(cup_at({480, 0, 200}), 200, true);
  REQUIRE(world.held_pellet() == 1);
  // The cap (8 mm above the centre) against the cup lip: without that it would hang 0.8 mm low
  // and 1 mm low after a lift that broke the seal at the tolerance, which jams a 0.3 mm bore.
  CHECK(world.held_pose()->center_mm.isApprox(Eigen::Vector3d(480, 0, 192), 1e-9));
}

TEST_CASE("misplaced cup: 3 mm off the cap centre or over a gap never gives vacuum ok", "[sim_cell][world]") {
  for (const Eigen::Vector3d& at : {Eigen::Vector3d(483, 0, 116), Eigen::Vector3d(480, 3, 116),
                                    Eigen::Vector3d(500, 0, 116)}) {
    CellWorld world(test_pile(), test_config(), CellWorldOptions{}, 7);
    Script s{world};
    s.start(cup_at(at + Eigen::Vector3d(0, 0, 30)));
    s.move(cup_at(at), 100, false);
    s.hold(300, true);
    CHECK_FALSE(world.vacuum_ok());
    CHECK_FALSE(world.sealed_pellet());
    CHECK(world.vacuum_mbar() == Approx(CellWorldOptions{}.vacuum_open_cup_mbar).margin(1));
    s.move(cup_at(at + Eigen::Vector3d(0, 0, 50)), 100, true);
    CHECK_FALSE(world.held_pellet());
    CHECK(in_pile(world.pile(), 1));
  }
}

TEST_CASE("cup at 30 deg to the cap leaks; at 8 deg it seals", "[sim_cell][world]") {
  for (const double tilt : {30.0, 8.0}) {
    CellWorldOptions options;
    options.tool_radius_mm = 4;  // only the cup, so the tilted tool body does not push the pellet
    CellWorld world(test_pile(), test_config(), options, 7);
    Script s{world};
    s.start(cup_at({480, 0, 140}, tilt));
    s.move(cup_at({480, 0, 116}, tilt), 100, false);
    s.hold(200, true);
    CHECK(world.vacuum_ok() == (tilt < 10));
  }
}

TEST_CASE("the tool leaving before the vacuum holds breaks the seal and leaves the pellet", "[sim_cell][world]") {
  CellWorld world(test_pile(), test_config(), CellWorldOptions{}, 7);
  Script s{world};
  s.start(cup_at({480, 0, 116}));
  s.hold(4, true);  // 800 (1 - e^(-4/30)) = 100 mbar < hold 200
  s.move(cup_at({480, 0, 150}), 100, true);
  CHECK_FALSE(world.held_pellet());
  CHECK(in_pile(world.pile(), 1));
  const auto events = world.drain_events();
  CHECK(events_of(events, WorldEventKind::unsealed).size() == 1);
  CHECK(events_of(events, WorldEventKind::picked).empty());
}

TEST_CASE("held pellet released tilted over a tube jams it; the next one cannot enter", "[sim_cell][world]") {
  CellWorld world(test_pile(), test_config(), CellWorldOptions{}, 7);
  Script s{world};
  pick_standing(s);
  REQUIRE(world.held_pellet() == 1);
  s.move(cup_at({700, -60, 201}, 5), 600, true);  // pellet axis 5 deg off vertical > 2.18
  CHECK(tilt_deg(world.held_pose()->axis) == Approx(5).margin(1e-9));
  s.hold(40, false);
  CHECK(world.tube(0).jammed_pellet == 1);
  CHECK(world.tube(0).contents.empty());
  const auto jams = events_of(world.drain_events(), WorldEventKind::jammed);
  REQUIRE(jams.size() == 1);
  CHECK(jams[0].tube == 0);
  CHECK(jams[0].detail.find("tilt 5.00") != std::string::npos);
  CHECK(world.clear_jam(0) == 1);
  CHECK_FALSE(world.tube(0).jammed_pellet);
  CHECK_THROWS_AS(world.tube(5), LimitError);
}

TEST_CASE("held pellet slightly off the tube axis jams; within the clearance it drops in", "[sim_cell][world]") {
  for (const double offset : {0.2, 0.5}) {
    CellWorld world(test_pile(), test_config(), CellWorldOptions{}, 7);
    Script s{world};
    pick_standing(s);
    s.move(cup_at({700 + offset, 36, 201}), 600, true);
    s.hold(40, false);
    const bool fits = offset < 0.3;  // (12.6 - 12) / 2
    CHECK(world.tube(4).contents.size() == (fits ? 1u : 0u));
    CHECK(world.tube(4).jammed_pellet.has_value() == !fits);
    // The mouth beam: a pulse of mouth_beam_pulse_ms for the pellet that went in, steady for a jam.
    CHECK(world.mouth_beam_interrupted(4));
    CHECK_FALSE(world.mouth_beam_interrupted(3));
    s.hold(200, false);
    CHECK(world.mouth_beam_interrupted(4) == !fits);
  }
}

TEST_CASE("the mouth beam: pulse timing, a jam keeps it interrupted, a miss never touches it", "[sim_cell][world]") {
  const CellWorldOptions options;
  {
    CellWorld world(test_pile(), test_config(), options, 7);
    Script s{world};
    pick_standing(s);
    s.move(cup_at({700, 36, 201}), 600, true);
    std::int64_t released_ns = -1, first_ns = -1, last_ns = -1;
    for (int i = 0; i < 100; ++i) {
      s.hold(4, false);
      for (const WorldEvent& e : world.drain_events())
        if (e.kind == WorldEventKind::inserted) released_ns = e.t_ns;
      if (world.mouth_beam_interrupted(4)) {
        if (first_ns < 0) first_ns = s.t_ns;
        last_ns = s.t_ns;
      }
    }
    REQUIRE(released_ns > 0);
    CHECK(static_cast<double>(first_ns - released_ns) * 1e-6 == Approx(options.mouth_beam_delay_ms).margin(4));
    CHECK(static_cast<double>(last_ns - first_ns) * 1e-6 == Approx(options.mouth_beam_pulse_ms).margin(4));
    CHECK_THROWS_AS(world.mouth_beam_interrupted(6), LimitError);
  }
  {
    CellWorld world(test_pile(), test_config(), options, 7);
    world.inject_jam(4);
    Script s{world};
    pick_standing(s);
    s.move(cup_at({700, 36, 201}), 600, true);  // on the axis: it would fit
    s.hold(400, false);
    REQUIRE(world.tube(4).jammed_pellet == 1);
    CHECK(world.mouth_beam_interrupted(4));
    const auto jams = events_of(world.drain_events(), WorldEventKind::jammed);
    REQUIRE(jams.size() == 1);
    CHECK(jams[0].detail == "injected jam");
    world.clear_jam(4);
    CHECK_FALSE(world.mouth_beam_interrupted(4));
  }
  {
    CellWorld world(test_pile(), test_config(), options, 7);
    Script s{world};
    pick_standing(s);
    s.move(cup_at({715, 36, 201}), 600, true);  // 15 mm beside the mouth: beside the rack
    for (int i = 0; i < 100; ++i) {
      s.hold(4, false);
      for (int t = 0; t < world.tube_count(); ++t) CHECK_FALSE(world.mouth_beam_interrupted(t));
    }
    CHECK(world.lost_pellets().size() == 1);
  }
}

TEST_CASE("released away from the tubes over the bin it falls back on top of the pile", "[sim_cell][world]") {
  CellWorldOptions options;
  options.fall_scatter_mm = 0;
  CellWorld world(test_pile(), test_config(), options, 7);
  Script s{world};
  pick_standing(s);
  // Tool turned 90 deg about x: the held pellet lies along y, its centre 8 mm from the cup, here
  // straight above the middle of pellet 2 (which lies along x).
  s.move(cup_at({520, 8, 150}, 90), 300, true);
  CHECK(world.held_pose()->center_mm.isApprox(Eigen::Vector3d(520, 0, 150), 1e-9));
  CHECK(std::abs(world.held_pose()->axis.y()) == Approx(1));
  s.hold(40, false);
  const auto fell = events_of(world.drain_events(), WorldEventKind::fell_back);
  REQUIRE(fell.size() == 1);
  REQUIRE(in_pile(world.pile(), 1));
  const PelletTruth& back = world.pile().pellets.back();
  CHECK(back.id == 1);
  CHECK(back.cls == PelletClass::lying);
  // Crossed on top of pellet 2 (centre z 106): centres one diameter apart.
  CHECK(back.pose.center_mm.z() == Approx(118).margin(0.05));
  CHECK(penetration_mm(back.pose, world.pile().pellets.front().pose) == 0);
  CHECK(back.exposed_fraction > 0.9);  // on top: exposure was recomputed
}

TEST_CASE("released outside bin and tubes the pellet is lost", "[sim_cell][world]") {
  CellWorld world(test_pile(), test_config(), CellWorldOptions{}, 7);
  Script s{world};
  pick_standing(s);
  s.move(cup_at({620, 0, 200}), 300, true);
  s.hold(40, false);
  CHECK(world.lost_pellets() == std::vector<int>{1});
  CHECK_FALSE(in_pile(world.pile(), 1));
}

TEST_CASE("tool coming down beside a neighbour pushes it away; a clean approach does not", "[sim_cell][world]") {
  for (const double x : {500.0, 505.0}) {  // tool radius 10; pellet 2's end is at x 512
    CellWorld world(test_pile(), test_config(), CellWorldOptions{}, 7);
    Script s{world};
    s.start(cup_at({x, 0, 150}));
    s.move(cup_at({x, 0, 104}), 300, false);
    const auto nudges = events_of(world.drain_events(), WorldEventKind::nudged);
    const PelletTruth& p2 = world.pile().pellets[1];
    if (x == 500.0) {
      CHECK(nudges.empty());
      CHECK(p2.pose.center_mm.isApprox(Eigen::Vector3d(520, 0, 106)));
      continue;
    }
    REQUIRE_FALSE(nudges.empty());
    for (const WorldEvent& e : nudges) {
      CHECK(e.pellet == 2);
      CHECK(e.displacement_mm.x() > 0);  // away from the tool axis
      CHECK(e.displacement_mm.y() == Approx(0).margin(1e-9));
    }
    // The 3 mm overlap is pushed out until what is left is below the contact threshold.
    CHECK(p2.pose.center_mm.x() >= 523 - CellWorldOptions{}.nudge_contact_mm - 0.05);
    CHECK(p2.pose.center_mm.x() <= 523 + CellWorldOptions{}.nudge_max_step_mm);
    CHECK(p2.pose.center_mm.z() == Approx(106));
    const Cylinder tool = tool_volume(s.pose, 10, 80);
    CHECK(penetration_mm(tool, p2.pose) <= CellWorldOptions{}.nudge_contact_mm);
    CHECK(world.pile().pellets[0].pose.center_mm.isApprox(Eigen::Vector3d(480, 0, 108)));
  }
}

TEST_CASE("a held pellet dragged sideways through a neighbour pushes it", "[sim_cell][world]") {
  CellWorld world(test_pile(), test_config(), CellWorldOptions{}, 7);
  Script s{world};
  pick_standing(s);
  // Down again beside pellet 2 with pellet 1 on the cup: its bottom at z 104, below pellet 2's
  // top (112), then sideways into pellet 2's end (x 512). The tool body itself stays above 112.
  s.move(cup_at({495, 0, 120}), 200, true);
  world.drain_events();
  s.move(cup_at({500, 0, 120}), 100, true);  // held pellet reaches x 506: clear of x 512
  CHECK(events_of(world.drain_events(), WorldEventKind::nudged).empty());
  s.move(cup_at({508, 0, 120}), 100, true);  // reaches x 514: 2 mm into pellet 2
  const auto nudges = events_of(world.drain_events(), WorldEventKind::nudged);
  REQUIRE_FALSE(nudges.empty());
  for (const WorldEvent& e : nudges) CHECK(e.pellet == 2);
  CHECK(world.held_pellet() == 1);
  CHECK(penetration_mm(*world.held_pose(), world.pile().pellets[0].pose) <= CellWorldOptions{}.nudge_contact_mm);
}
