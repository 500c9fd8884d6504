// Pick point, approach, feasibility, order and batch on hand-made detections.
#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>

#include "core/geometry/cylinder_surface.h"
#include "core/picking/pick_planner.h"

using namespace pelletcell;

namespace {

PickParams params() {
  PickParams p;
  p.bin.x_min_mm = 0, p.bin.x_max_mm = 100, p.bin.y_min_mm = 0, p.bin.y_max_mm = 80;
  p.bin.floor_z_mm = 0, p.bin.wall_height_mm = 50;
  p.cup_diameter_mm = 8;
  p.cup_max_tilt_deg = 30;
  return p;
}

Detection pellet(double x, double y, double tilt_deg, double azimuth_deg = 0, double z_lift = 0) {
  Detection d;
  const double t = tilt_deg * std::numbers::pi / 180, a = azimuth_deg * std::numbers::pi / 180;
  d.pose.axis = canonical_axis({std::sin(t) * std::cos(a), std::sin(t) * std::sin(a), std::cos(t)});
  d.pose.center_mm = {x, y, 0};
  d.pose.center_mm.z() = half_extents(d.pose).z() + z_lift;
  d.cls = classify_tilt(tilt_deg);
  return d;
}

PickPlan plan(const std::vector<Detection>& dets, const PickParams& p = params()) {
  return plan_picks(dets, std::vector<double>(dets.size(), 1.0), p);
}

}  // namespace

TEST_CASE("standing: centre of the top cap, straight down", "[picking]") {
  const auto d = pellet(50, 40, 0);
  const auto pl = plan({d});
  REQUIRE(pl.picks[0].pickable);
  CHECK(pl.picks[0].reason.empty());
  CHECK(pl.picks[0].on_cap);
  CHECK((pl.picks[0].pick_point_mm - Eigen::Vector3d(50, 40, 16)).norm() < 1e-9);
  CHECK(pl.picks[0].approach.z() == Approx(1));
  CHECK(pl.batch == std::vector<int>{0});
}

TEST_CASE("lying: top line of the mantle at the middle, along the surface normal", "[picking]") {
  const auto pl = plan({pellet(50, 40, 90, 30)});
  REQUIRE(pl.picks[0].pickable);
  CHECK_FALSE(pl.picks[0].on_cap);
  CHECK((pl.picks[0].pick_point_mm - Eigen::Vector3d(50, 40, 12)).norm() < 1e-9);
  CHECK(pl.picks[0].approach.z() == Approx(1));
}

TEST_CASE("tilted: the face whose normal is closer to vertical, within the tilt limit", "[picking]") {
  const auto mostly_up = plan({pellet(50, 40, 20, 0)});
  REQUIRE(mostly_up.picks[0].pickable);
  CHECK(mostly_up.picks[0].on_cap);
  const auto mostly_flat = plan({pellet(50, 40, 70, 0)});
  REQUIRE(mostly_flat.picks[0].pickable);
  CHECK_FALSE(mostly_flat.picks[0].on_cap);
  const Detection d = pellet(50, 40, 70, 0);
  CHECK(std::abs(surface_distance(d.pose, mostly_flat.picks[0].pick_point_mm)) < 1e-9);
  CHECK(std::acos(mostly_flat.picks[0].approach.z()) * 180 / std::numbers::pi == Approx(20).margin(1e-6));
  const auto half_way = plan({pellet(50, 40, 45, 0)});
  CHECK_FALSE(half_way.picks[0].pickable);
  CHECK(half_way.picks[0].reason.find("tilted") != std::string::npos);
  CHECK(half_way.batch.empty());
}

TEST_CASE("cup feasibility: cap too small, mantle sag beyond tolerance", "[picking]") {
  PickParams p = params();
  p.cup_diameter_mm = 12;  // as wide as the pellet
  const auto standing = plan({pellet(50, 40, 0)}, p);
  CHECK_FALSE(standing.picks[0].pickable);
  CHECK(standing.picks[0].reason.find("cap") != std::string::npos);
  p.cup_diameter_mm = 8;
  p.mantle_sag_tolerance_mm = 1.0;  // 8 mm cup on R 6: sag 1.53 mm
  const auto lying = plan({pellet(50, 40, 90)}, p);
  CHECK_FALSE(lying.picks[0].pickable);
  CHECK(lying.picks[0].reason.find("sag") != std::string::npos);
}

TEST_CASE("clearance: a neighbour in the tool path and the bin wall block a pick", "[picking]") {
  // A standing pellet with a lying one resting across its cap.
  const auto low = pellet(50, 40, 0);
  auto top = pellet(50, 40, 90, 0);
  top.pose.center_mm.z() = 16 + 6;
  const auto pl = plan({low, top});
  CHECK_FALSE(pl.picks[0].pickable);
  CHECK(pl.picks[0].reason.find("pellet 1") != std::string::npos);
  CHECK(pl.picks[1].pickable);
  CHECK(pl.order.front() == 1);
  // Standing in the corner: the cup fits, a wide tool body does not.
  PickParams p = params();
  p.tool_radius_mm = 9;
  const auto corner = plan({pellet(6.5, 40, 0)}, p);
  CHECK_FALSE(corner.picks[0].pickable);
  CHECK(corner.picks[0].reason.find("wall") != std::string::npos);
  p.tool_radius_mm = 0;
  CHECK(plan({pellet(6.5, 40, 0)}, p).picks[0].pickable);
}

TEST_CASE("a covered pellet and a barely exposed one are not pickable", "[picking]") {
  const auto pl = plan_picks({pellet(50, 40, 0)}, {0.3}, params());
  CHECK_FALSE(pl.picks[0].pickable);
  CHECK(pl.picks[0].reason.find("exposed") != std::string::npos);
}

TEST_CASE("batch: touching pellets are not picked from one scan, distant ones are", "[picking]") {
  const auto a = pellet(20, 20, 0), b = pellet(32.5, 20, 0);  // 0.5 mm gap: touching
  const auto c = pellet(70, 60, 90, 45);
  const auto pl = plan({a, b, c});
  for (const auto& p : pl.picks) CHECK(p.pickable);
  REQUIRE(pl.order.size() == 3);
  CHECK(pl.batch.size() == 2);
  const bool has_a = std::count(pl.batch.begin(), pl.batch.end(), 0) == 1;
  const bool has_b = std::count(pl.batch.begin(), pl.batch.end(), 1) == 1;
  CHECK(has_a != has_b);
  CHECK(std::count(pl.batch.begin(), pl.batch.end(), 2) == 1);
  // Far apart, the two standing ones can both be taken.
  const auto apart = plan({pellet(20, 20, 0), pellet(40, 20, 0)});
  CHECK(apart.batch.size() == 2);
}

TEST_CASE("batch: an earlier pick's tool path passing near a later pellet keeps it out", "[picking]") {
  // Two standing pellets 4 mm apart: not touching. The 8 mm cup's path over one keeps
  // 16 - 6 - 4 = 6 mm from the other.
  const std::vector<Detection> dets = {pellet(20, 20, 0), pellet(36, 20, 0)};
  PickParams p = params();
  CHECK(plan(dets, p).batch.size() == 2);
  p.batch_margin_mm = 7;  // a tool that may swing: needs 7 mm
  const auto pl = plan(dets, p);
  CHECK(pl.picks[0].pickable);
  CHECK(pl.picks[1].pickable);
  CHECK(pl.batch.size() == 1);
}

TEST_CASE("plan_picks refuses mismatched input", "[picking]") {
  CHECK_THROWS(plan_picks({pellet(50, 40, 0)}, {}, params()));
}

TEST_CASE("a pose the data does not fix is not picked: position along the axis guessed", "[picking]") {
  // A lying pellet whose ends are both hidden: the cup could land off its end or on a neighbour.
  auto guessed = pellet(50, 40, 90, 30);
  guessed.axial_position_observed = false;
  guessed.axial_uncertainty_mm = 2.5;
  const auto pl = plan({guessed, pellet(20, 20, 0)});
  CHECK_FALSE(pl.picks[0].pickable);
  CHECK(pl.picks[0].reason.find("along the axis") != std::string::npos);
  CHECK(pl.picks[0].reason.find("2.5") != std::string::npos);
  CHECK(pl.picks[1].pickable);
  CHECK(pl.batch == std::vector<int>{1});
  CHECK(pl.order.front() == 1);
}

TEST_CASE("a pose the data does not fix is not picked: large uncertainty or a weak fit", "[picking]") {
  PickParams p = params();
  auto uncertain = pellet(50, 40, 90, 30);
  uncertain.axial_uncertainty_mm = p.max_axial_uncertainty_mm + 0.2;
  CHECK_FALSE(plan({uncertain}, p).picks[0].pickable);
  uncertain.axial_uncertainty_mm = p.max_axial_uncertainty_mm - 0.2;
  CHECK(plan({uncertain}, p).picks[0].pickable);

  auto weak = pellet(50, 40, 0);
  weak.fit_rms_mm = p.max_fit_rms_mm + 0.05;
  const auto pl = plan({weak}, p);
  CHECK_FALSE(pl.picks[0].pickable);
  CHECK(pl.picks[0].reason.find("weak fit") != std::string::npos);
  weak.fit_rms_mm = p.max_fit_rms_mm - 0.05;
  CHECK(plan({weak}, p).picks[0].pickable);
}
