#pragma once
// Hand-made scenes for the planner suites that plan from a cloud (test_sequential_batch,
// test_batch_contacts): a 100 x 80 mm bin with 50 mm walls, 12 x 16 mm pellets placed by centre,
// tilt and azimuth, and the perfect top-down scan of them (known truth).
#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "core/geometry/cylinder_surface.h"
#include "core/picking/pick_planner.h"

namespace planner_scene {

using namespace pelletcell;

inline PickParams params() {
  PickParams p;
  p.pellet.diameter_mm = 12, p.pellet.length_mm = 16;
  p.bin.x_min_mm = 0, p.bin.x_max_mm = 100, p.bin.y_min_mm = 0, p.bin.y_max_mm = 80;
  p.bin.floor_z_mm = 0, p.bin.wall_height_mm = 50;
  p.cup_diameter_mm = 8;
  p.cup_max_tilt_deg = 30;
  return p;
}

// A pellet of params().pellet's size; z < 0 puts it on the floor (its lowest point at 0).
inline Detection pellet(double x, double y, double tilt_deg, double azimuth_deg = 0, double z = -1) {
  Detection d;
  const double t = tilt_deg * std::numbers::pi / 180, a = azimuth_deg * std::numbers::pi / 180;
  d.pose.axis = canonical_axis({std::sin(t) * std::cos(a), std::sin(t) * std::sin(a), std::cos(t)});
  d.pose.radius_mm = 6, d.pose.length_mm = 16;  // before the height: it depends on them
  d.pose.center_mm = {x, y, 0};
  d.pose.center_mm.z() = z >= 0 ? z : half_extents(d.pose).z();
  d.cls = classify_tilt(tilt_deg);
  return d;
}

// What a scanner straight above would measure: the highest surface at every 0.2 mm, floor included.
inline PointCloud scan_of(const std::vector<Detection>& pellets) {
  PointCloud cloud;
  for (double y = 0.1; y < 80; y += 0.2)
    for (double x = 0.1; x < 100; x += 0.2) {
      double z = 0;
      for (const auto& d : pellets)
        if (const auto hit = top_hit(d.pose, x, y)) z = std::max(z, hit->z);
      cloud.points_base_mm.emplace_back(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z));
    }
  return cloud;
}

inline bool in_batch(const PickPlan& plan, int i) {
  return std::count(plan.batch.begin(), plan.batch.end(), i) == 1;
}

}  // namespace planner_scene
