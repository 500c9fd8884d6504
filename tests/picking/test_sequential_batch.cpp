// The batch planned from the scan's cloud: pellets uncovered by earlier batch picks join after
// them; lying pellets whose position along the axis is a guess are picked on the mantle stretch
// the data shows. The cloud is a perfect top-down scan of the hand-made pellets (known truth).
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

#include "core/geometry/cylinder_surface.h"
#include "core/picking/pick_planner.h"
#include "planner_scene.h"

using namespace pelletcell;
using namespace planner_scene;

namespace {

std::ptrdiff_t position(const PickPlan& plan, int i) {
  return std::find(plan.batch.begin(), plan.batch.end(), i) - plan.batch.begin();
}

}  // namespace

TEST_CASE("sequential batch: a pellet lying across a standing one is picked first, then the standing one", "[picking]") {
  // The lying one rests on the cap's edge and hides more than half of it.
  const auto low = pellet(50, 40, 0);
  const auto top = pellet(50, 47, 90, 0, 16 + 6);
  const std::vector<Detection> dets = {low, top};
  const PickPlan plan = plan_picks(scan_of(dets), dets, params());
  REQUIRE(plan.batch == std::vector<int>{1, 0});
  CHECK(plan.picks[1].after.empty());
  CHECK(plan.picks[0].after == std::vector<int>{1});
  CHECK(plan.picks[0].pickable);
  CHECK(plan.picks[0].on_cap);
  // Seen from above less than half the cap shows; with the top one gone the rest is unknown,
  // neither for nor against it.
  CHECK(plan.picks[0].exposed >= params().min_exposed);
  CHECK(plan_picks(dets, std::vector<double>{0.4, 1.0}, params()).picks[0].reason.find("pellet 1") != std::string::npos);

  // The free-only plan (exposure given, no cloud) keeps the covered pellet for the next scan.
  const PickPlan free_plan = plan_picks(dets, std::vector<double>{0.3, 1.0}, params());
  CHECK(free_plan.batch == std::vector<int>{1});
  CHECK_FALSE(free_plan.picks[0].pickable);
}

TEST_CASE("sequential batch: a pellet hidden mostly by something that stays is still refused", "[picking]") {
  // The lying pellet on top is itself pinned: a third one lies across it, and that one is
  // vetoed (say no release is reachable). Nothing below may follow what is never picked.
  const auto low = pellet(50, 40, 0);
  const auto middle = pellet(50, 47, 90, 0, 16 + 6);
  const auto upper = pellet(56, 47, 90, 90, 16 + 12 + 6);
  const std::vector<Detection> dets = {low, middle, upper};
  const PickVeto veto = [](int detection, const PickCandidate&) {
    return detection == 2 ? std::string("no reachable release") : std::string();
  };
  const PickPlan plan = plan_picks(scan_of(dets), dets, params(), veto);
  CHECK(plan.batch.empty());
  CHECK_FALSE(plan.picks[2].pickable);
  CHECK(plan.picks[2].reason == "no reachable release");
  CHECK(plan.picks[1].reason.find("pellet 2") != std::string::npos);
  CHECK_FALSE(plan.picks[0].pickable);
  // Without the veto all three come out, top down.
  CHECK(plan_picks(scan_of(dets), dets, params()).batch == std::vector<int>{2, 1, 0});
}

TEST_CASE("sequential batch: side by side pellets still wait for a rescan", "[picking]") {
  const auto a = pellet(20, 20, 0), b = pellet(32.5, 20, 0);  // 0.5 mm apart: touching
  const auto far = pellet(70, 60, 90, 45);
  const std::vector<Detection> dets = {a, b, far};
  const PickPlan plan = plan_picks(scan_of(dets), dets, params());
  CHECK(plan.batch.size() == 2);
  CHECK(in_batch(plan, 0) != in_batch(plan, 1));
  CHECK(in_batch(plan, 2));
}

TEST_CASE("sequential batch: a pellet whose tool path an earlier pick clears joins after it", "[picking]") {
  // A tilted pellet leaning over a lying one's top line (not touching it) blocks the cup's way
  // down to it; once picked, the lying one is free.
  const auto lying = pellet(50, 40, 90, 90);
  auto leaning = pellet(50, 40 + 8.5, 0, 0, 6 + 12 + 1.5 + 8);  // standing just above-beside it
  leaning.pose.center_mm.y() = 40 + 5;
  const std::vector<Detection> dets = {lying, leaning};
  const PickPlan alone = plan_picks(std::vector<Detection>{lying, leaning}, std::vector<double>{1.0, 1.0}, params());
  REQUIRE_FALSE(alone.picks[0].pickable);
  REQUIRE(alone.picks[0].reason.find("tool path hits pellet 1") != std::string::npos);
  const PickPlan plan = plan_picks(scan_of(dets), dets, params());
  REQUIRE(in_batch(plan, 1));
  REQUIRE(in_batch(plan, 0));
  CHECK(position(plan, 1) < position(plan, 0));
  CHECK(plan.picks[0].after == std::vector<int>{1});
}

TEST_CASE("guessed position along the axis: the cup goes on the mantle stretch the data shows", "[picking]") {
  // Lying along x; the data shows x in [44, 54] of its mantle (the detection's centre at 50 is a
  // guess, the true one may be anywhere in [46, 52]).
  auto d = pellet(50, 40, 90, 0);
  d.axial_position_observed = false;
  d.axial_uncertainty_mm = 3;
  d.observed_run_lo_mm = -6, d.observed_run_hi_mm = 4;
  const PickPlan plan = plan_picks(std::vector<Detection>{d}, std::vector<double>{1.0}, params());
  REQUIRE(plan.picks[0].pickable);
  CHECK(plan.picks[0].pick_point_mm.x() == Approx(49));  // middle of the stretch
  CHECK(plan.picks[0].pick_point_mm.z() == Approx(12));
  CHECK(plan.picks[0].axial_slack_mm == Approx(4));      // |4 - 8| and |-6 + 8|: the worse side
  // Wherever in the slack the pellet really is, the 8 mm cup at 49 stays on its mantle.
  for (double true_x : {46.0, 52.0}) CHECK(std::abs(49 - true_x) <= 8 - 4);

  // A stretch too short for the cup and its margins: not picked, and the reason says why.
  d.observed_run_lo_mm = -4, d.observed_run_hi_mm = 4;
  const PickPlan short_run = plan_picks(std::vector<Detection>{d}, std::vector<double>{1.0}, params());
  CHECK_FALSE(short_run.picks[0].pickable);
  CHECK(short_run.picks[0].reason.find("along the axis not in the data (+-3 mm)") != std::string::npos);

  // A standing pellet's cap is where its unknown end is: never picked on a guess.
  auto standing = pellet(50, 40, 0);
  standing.axial_position_observed = false;
  standing.axial_uncertainty_mm = 3;
  standing.observed_run_lo_mm = -6, standing.observed_run_hi_mm = 4;
  CHECK_FALSE(plan_picks(std::vector<Detection>{standing}, std::vector<double>{1.0}, params()).picks[0].pickable);
}

TEST_CASE("guessed position along the axis: its possible extent keeps other tool paths away", "[picking]") {
  // A standing pellet with a wide tool body (radius 7) and, beside it at cap height, a lying one
  // whose detected end keeps 1.5 mm from that body; its position along the axis is a guess that
  // may put the end 4 mm further: then the tool could hit it.
  PickParams p = params();
  p.tool_radius_mm = 7;
  const auto standing = pellet(70, 40, 0);
  auto guessed = pellet(70 - 7 - 1.5 - 8, 40, 90, 0, 16);
  guessed.axial_position_observed = false;
  guessed.axial_uncertainty_mm = 3;
  guessed.observed_run_lo_mm = -6, guessed.observed_run_hi_mm = 4;
  auto known = guessed;
  known.axial_position_observed = true;
  known.axial_uncertainty_mm = 0;
  const PickPlan known_plan = plan_picks(std::vector<Detection>{known, standing}, std::vector<double>{1.0, 1.0}, p);
  CHECK(known_plan.picks[1].pickable);
  const PickPlan plan = plan_picks(std::vector<Detection>{guessed, standing}, std::vector<double>{1.0, 1.0}, p);
  CHECK_FALSE(plan.picks[1].pickable);
  CHECK(plan.picks[1].reason.find("tool path hits pellet 0") != std::string::npos);
}
