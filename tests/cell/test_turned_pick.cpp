// The turned mantle pick against known geometry: the default demo bin's corner pellet (leaning
// 15 deg on another, 10 mm from the x_min wall), whose top-line normal leans toward that wall.
#include <catch2/catch.hpp>
#include <cmath>

#include "core/cell/turned_pick.h"
#include "core/geometry/cylinder_surface.h"
#include "world_devices.h"

using namespace pelletcell;
using namespace pelletcell::cell;
using namespace pelletcell::cell::testing;

namespace {

Detection pellet_at(const Eigen::Vector3d& centre, const Eigen::Vector3d& axis, const CellConfig& config) {
  Detection d;
  d.pose.center_mm = centre;
  d.pose.axis = canonical_axis(axis.normalized());
  d.pose.radius_mm = 0.5 * config.pellet.diameter_mm;
  d.pose.length_mm = config.pellet.length_mm;
  d.cls = classify_tilt(tilt_deg(d.pose.axis));
  d.fit_rms_mm = 0.05;
  return d;
}

double tilt_from_vertical_deg(const Eigen::Vector3d& n) { return std::acos(n.normalized().z()) * 180 / 3.14159265358979; }

}  // namespace

TEST_CASE("a wall-blocked leaning pellet gets a pick turned toward the bin centre", "[cell][turned_pick]") {
  const CellConfig config = sim_cell_config();
  const PickParams params = pick_params_from_config(config);
  const std::vector<Detection> pile = {
      pellet_at({450.0, 31.0, 117.5}, {0.849, 0.461, 0.259}, config),  // leans 15 deg, low end at x_min
      pellet_at({454.0, 29.8, 106.05}, {-0.027, -1.0, 0.0}, config),   // the one it rests on
  };
  const Detection& leaning = pile[0];
  const Eigen::Vector3d top = up_perpendicular(leaning.pose.axis);
  REQUIRE(top.x() < -0.1);  // the top line's normal leans toward x_min
  CHECK_FALSE(tool_path_clear(pile, 0, leaning.pose.center_mm + leaning.pose.radius_mm * top, top, params));

  const std::optional<TurnedPick> turned = turned_mantle_pick(pile, 0, params);
  REQUIRE(turned);
  const PickCandidate& c = turned->candidate;
  CHECK(std::abs(turned->turn_deg) > 0);
  CHECK(tilt_from_vertical_deg(c.approach) <= params.cup_max_tilt_deg);
  CHECK(c.approach.x() > top.x());  // turned away from the x_min wall
  CHECK(std::abs(c.approach.dot(leaning.pose.axis)) < 1e-9);              // a mantle normal
  CHECK(std::abs(surface_distance(leaning.pose, c.pick_point_mm)) < 1e-6);  // on the mantle
  CHECK(tool_path_clear(pile, 0, c.pick_point_mm, c.approach, params));
  // Its path clears the walls: 80 mm out along the approach, the tool (cup radius) stays inside
  // the bin by the clearance until above the wall tops.
  const double r = std::max(0.5 * params.cup_diameter_mm, params.tool_radius_mm);
  for (double s = 2; s <= 80; s += 1) {
    const Eigen::Vector3d q = c.pick_point_mm + s * c.approach;
    if (q.z() - r > config.bin.floor_z_mm + config.bin.wall_height_mm) break;
    CHECK(q.x() - r >= config.bin.x_min_mm + params.clearance_mm);
    CHECK(q.y() + r <= config.bin.y_max_mm - params.clearance_mm);
  }
}

TEST_CASE("no turned pick where it cannot seal or clear", "[cell][turned_pick]") {
  const CellConfig config = sim_cell_config();
  const PickParams params = pick_params_from_config(config);
  // Standing: a cap pick, nothing to turn.
  CHECK_FALSE(turned_mantle_pick({pellet_at({500, 0, 108}, {0, 0, 1}, config)}, 0, params));
  // Position along the axis not known: the cup could land off the pellet.
  Detection guessed = pellet_at({450.0, 31.0, 117.5}, {0.849, 0.461, 0.259}, config);
  guessed.axial_position_observed = false;
  guessed.axial_uncertainty_mm = 3;
  CHECK_FALSE(turned_mantle_pick({guessed}, 0, params));
  // Every turn that stays within the cup tilt passes through a pellet standing right above it.
  const Detection lying = pellet_at({500, 0, 106}, {1, 0, 0}, config);
  const Detection over = pellet_at({500, 0, 130}, {1, 0, 0}, config);
  CHECK_FALSE(turned_mantle_pick({lying, over}, 0, params));
  CHECK_FALSE(turned_mantle_pick({lying}, 5, params));  // no such detection
}
