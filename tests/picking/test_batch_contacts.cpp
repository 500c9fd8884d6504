// The planner's rules for neighbours (hand-made detections, perfect top-down scans): the cup
// turned on the mantle away from a neighbour over the top line, touching pellets that rest on
// the floor by themselves in one batch, no pick whose lift presses into a neighbour, and the
// reason of a refused pellet naming what keeps it once the batch is gone.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/geometry/cylinder_surface.h"
#include "core/picking/pick_planner.h"
#include "planner_scene.h"

using namespace pelletcell;
using namespace planner_scene;

namespace {

// Smallest gap between the tool (radius r, 80 mm from p along n) and a pellet's surface.
double tool_clearance(const Eigen::Vector3d& p, const Eigen::Vector3d& n, double r, const Cylinder& c) {
  double gap = 1e9;
  for (const auto& q : sample_surface(c, 0.5)) {
    const double t = std::clamp((q - p).dot(n), 0.0, 80.0);
    gap = std::min(gap, (q - (p + t * n)).norm() - r);
  }
  return gap;
}

const auto kNever = [](int detection, const PickCandidate&) {
  return detection == 1 ? std::string("no reachable release") : std::string();
};

}  // namespace

TEST_CASE("turned mantle pick: the cup turns away from a neighbour over the top line", "[picking][turned]") {
  // A standing pellet hangs above-beside the lying one's top line (7.5 mm over it, 2 mm over the
  // top line's tool path); it is never picked here (vetoed), so only a turned cup gets the lying one.
  const auto lying = pellet(50, 40, 90, 0);
  auto over = pellet(50, 48, 0, 0, 6 + 12 + 1.5 + 8);
  const std::vector<Detection> dets = {lying, over};
  const PointCloud cloud = scan_of(dets);

  const PickPlan top_only = plan_picks(cloud, dets, params(), kNever);
  REQUIRE_FALSE(top_only.picks[0].pickable);
  CHECK(top_only.picks[0].reason.find("tool path hits pellet 1") != std::string::npos);

  PickParams p = params();
  p.mantle_turn_max_deg = 60;
  const PickPlan plan = plan_picks(cloud, dets, p, kNever);
  INFO(plan.picks[0].reason);
  REQUIRE(in_batch(plan, 0));
  const PickCandidate& c = plan.picks[0];
  CHECK(c.turn_deg != 0);
  CHECK(c.approach.y() < 0);  // away from the neighbour at +y
  CHECK(std::acos(c.approach.z()) * 180 / std::numbers::pi <= p.cup_max_tilt_deg - 2 + 1e-9);
  CHECK(std::abs(c.approach.dot(lying.pose.axis)) < 1e-9);             // a mantle normal
  CHECK(std::abs(surface_distance(lying.pose, c.pick_point_mm)) < 1e-9);  // on the mantle
  CHECK(tool_clearance(c.pick_point_mm, c.approach, 4, over.pose) >= p.clearance_mm);
  // The smallest turn that clears the tool path and the lift: 5 deg less does not.
  const double less = std::abs(c.turn_deg) - 5;
  const Eigen::Vector3d n_less =
      Eigen::AngleAxisd((c.turn_deg > 0 ? 1 : -1) * less * std::numbers::pi / 180, lying.pose.axis) *
      up_perpendicular(lying.pose.axis);
  CHECK((tool_clearance(lying.pose.center_mm + 6 * n_less, n_less, 4, over.pose) < p.clearance_mm ||
         !lift_hits(dets, 0, n_less, p).empty()));
  CHECK(lift_hits(dets, 0, c.approach, p).empty());

  // Position along the axis not fixed by the data: no turned pick (the reason stays the top line's).
  auto guessed = lying;
  guessed.axial_position_observed = false;
  guessed.axial_uncertainty_mm = 3;
  guessed.observed_run_lo_mm = -7, guessed.observed_run_hi_mm = 7;
  const std::vector<Detection> guessed_dets = {guessed, over};
  const PickPlan guessed_plan = plan_picks(cloud, guessed_dets, p, kNever);
  CHECK_FALSE(guessed_plan.picks[0].pickable);
  CHECK(guessed_plan.picks[0].reason.find("tool path hits pellet 1") != std::string::npos);
}

TEST_CASE("touching pellets resting on the floor by themselves go in one batch", "[picking][contacts]") {
  const auto a = pellet(20, 20, 90, 0), b = pellet(20, 32.5, 90, 0);  // side by side, 0.5 mm apart
  const auto far = pellet(70, 60, 90, 45);
  const std::vector<Detection> dets = {a, b, far};
  const PickPlan off = plan_picks(scan_of(dets), dets, params());
  CHECK(off.batch.size() == 2);  // one of a, b waits
  const int waiting = in_batch(off, 0) ? 1 : 0;
  CHECK(off.picks[static_cast<std::size_t>(waiting)].waits == "touches batch pellet " + std::to_string(1 - waiting));

  PickParams p = params();
  p.follow_touching_at_rest = true;
  const PickPlan on = plan_picks(scan_of(dets), dets, p);
  CHECK(on.batch.size() == 3);

  // A leaning one (20 deg off level: it may rest on the other) never follows a pellet it touches.
  auto leaning = pellet(20, 32.5, 70, 0, 8);
  const std::vector<Detection> with_leaning = {a, leaning};
  const PickPlan lean = plan_picks(scan_of(with_leaning), with_leaning, p);
  CHECK((lean.batch.size() < 2 || lean.batch.front() == 1));
}

TEST_CASE("no pick whose lift presses into a neighbour", "[picking][contacts]") {
  // A standing pellet hangs 5 mm over the lying one's edge: clear of its tool path (1.2 mm), but in
  // the way of the pellet itself when it is lifted out.
  const auto lying = pellet(50, 40, 90, 0);
  const auto over = pellet(50, 51.2, 0, 0, 6 + 3 + 5 + 8);
  const std::vector<Detection> dets = {lying, over};
  REQUIRE(tool_clearance(lying.pose.center_mm + Eigen::Vector3d(0, 0, 6), Eigen::Vector3d::UnitZ(), 4, over.pose) >
          params().clearance_mm);
  CHECK(lift_hits(dets, 0, Eigen::Vector3d::UnitZ(), params()) == std::vector<int>{1});
  CHECK(lift_hits(dets, 1, Eigen::Vector3d::UnitZ(), params()).empty());
  const PickPlan vetoed = plan_picks(scan_of(dets), dets, params(), kNever);
  CHECK_FALSE(vetoed.picks[0].pickable);
  CHECK(vetoed.picks[0].reason.find("press into pellet 1") != std::string::npos);
  // Picked first, it frees the lying one in the same batch.
  const PickPlan plan = plan_picks(scan_of(dets), dets, params());
  CHECK(plan.batch == std::vector<int>{1, 0});
  CHECK(plan.picks[0].after == std::vector<int>{1});
}

TEST_CASE("a refused pellet's reason names what keeps it once the batch is gone", "[picking][contacts]") {
  // 2 hangs over 1's top line and is picked first; 3 (never picked: vetoed) hangs over 1's corner,
  // clear of its tool path but in the way of 1 lifted out. With 2 gone, 3 is what keeps 1: its
  // reason must say so, not name 2 (what failed first with nothing gone).
  const auto side = pellet(50, 27.5, 90, 0);
  const auto lying = pellet(50, 40, 90, 0);
  const auto over = pellet(50, 47, 0, 0, 6 + 12 + 1.5 + 8);
  const auto beyond = pellet(38.5, 34, 0, 0, 30);
  const std::vector<Detection> dets = {side, lying, over, beyond};
  const PickVeto never_3 = [](int detection, const PickCandidate&) {
    return detection == 3 ? std::string("no reachable release") : std::string();
  };
  const PickPlan plan = plan_picks(scan_of(dets), dets, params(), never_3);
  REQUIRE(in_batch(plan, 2));
  REQUIRE_FALSE(in_batch(plan, 1));
  INFO(plan.picks[1].reason);
  CHECK(plan.picks[1].reason.find("pellet 2") == std::string::npos);
  CHECK(plan.picks[1].reason.find("pellet 3") != std::string::npos);
  // With nothing gone the first failing check names 2.
  CHECK(plan_picks(dets, std::vector<double>{1, 1, 1, 1}, params()).picks[1].reason.find("pellet 2") != std::string::npos);
}
