// Scan passes, recovery views and the floor coverage of an empty-bin decision (scan_views.h).
#include "core/cell/scan_views.h"

#include <algorithm>
#include <cmath>

#include "core/geometry/cylinder_surface.h"
#include "core/geometry/kuka.h"
#include "core/motion/bin_sweep.h"

namespace pelletcell::cell {
namespace {

constexpr int kPassCount = 3;          // bin_sweep passes 0, 1, 2 are distinct views
constexpr double kSampleStepMm = 2.0;
constexpr double kRayStepMm = 0.5;
constexpr double kOccluderGrowMm = 0.5;  // a ray stepped 0.5 mm cannot skip through this skin

// A segment from p (inside the bin, below the wall tops) to a viewpoint above the walls is clear
// of the walls iff it is still inside the bin box where it crosses the wall-top plane (the box is
// convex).
bool clear_of_walls(const Eigen::Vector3d& p, const Eigen::Vector3d& viewpoint, const BinSpec& bin) {
  const double wall_top = bin.floor_z_mm + bin.wall_height_mm;
  if (!(viewpoint.z() > wall_top)) return false;
  if (p.z() >= wall_top) return true;
  const double t = (wall_top - p.z()) / (viewpoint.z() - p.z());
  const Eigen::Vector3d q = p + t * (viewpoint - p);
  return q.x() >= bin.x_min_mm && q.x() <= bin.x_max_mm && q.y() >= bin.y_min_mm && q.y() <= bin.y_max_mm;
}

struct PassGeometry {
  Eigen::Vector3d origin_start, along;  // sensor origin at the constant-speed start, unit direction
  double length_mm = 0;
  Eigen::Matrix3d R_base_sensor;
};

PassGeometry geometry_of(const CellConfig& config, int pass) {
  const BinSweep sweep = plan_bin_sweep(config, pass, CartesianLimits::from(config.robot));
  const Eigen::Isometry3d T_flange_sensor = to_isometry(config.scanner.T_flange_sensor);
  PassGeometry g;
  const Eigen::Isometry3d T_from = sweep.T_base_flange_from * T_flange_sensor;
  const Eigen::Vector3d delta = (sweep.T_base_flange_to * T_flange_sensor).translation() - T_from.translation();
  g.origin_start = T_from.translation();
  g.length_mm = delta.norm();
  g.along = delta / g.length_mm;
  g.R_base_sensor = T_from.linear();
  return g;
}

// Whether the segment from p to a viewpoint passes through an occluder (sampled every 0.5 mm
// against occluders grown by as much, up to the highest occluder top).
bool blocked(const Eigen::Vector3d& p, const Eigen::Vector3d& viewpoint, const std::vector<Cylinder>& occluders,
             double top_z) {
  if (occluders.empty()) return false;
  const Eigen::Vector3d d = viewpoint - p;
  const double length = d.norm();
  if (!(length > 0)) return false;
  const Eigen::Vector3d u = d / length;
  for (double s = kRayStepMm; s <= length; s += kRayStepMm) {
    const Eigen::Vector3d q = p + s * u;
    if (q.z() > top_z) break;  // the ray rises: above every occluder from here on
    for (const Cylinder& c : occluders) {
      if (surface_distance(c, q) < kOccluderGrowMm) return true;
    }
  }
  return false;
}

bool pass_sees(const PassGeometry& g, const CellConfig& config, const Eigen::Vector3d& p,
               const std::vector<Cylinder>& occluders = {}, double occluder_top_z = 0) {
  // The laser plane holds the laser line (sensor x) and the view axis (sensor z); it moves along
  // the sweep. The profile that lit p is the one whose plane passes through p.
  const Eigen::Vector3d normal = g.R_base_sensor.col(1);
  const double denominator = g.along.dot(normal);
  if (std::abs(denominator) < 1e-9) return false;
  const double s = (p - g.origin_start).dot(normal) / denominator;
  if (s < 0 || s > g.length_mm) return false;
  const Eigen::Vector3d laser = g.origin_start + s * g.along;
  const Eigen::Vector3d ray_sensor = g.R_base_sensor.transpose() * (p - laser);
  if (!(ray_sensor.z() > 0)) return false;
  const double fan_deg = std::atan2(std::abs(ray_sensor.x()), ray_sensor.z()) * 180.0 / 3.14159265358979323846;
  if (fan_deg > config.scanner.fan_half_angle_deg) return false;
  const Eigen::Vector3d detector = laser + g.R_base_sensor * config.scanner.detector_p_sensor_mm;
  return clear_of_walls(p, laser, config.bin) && clear_of_walls(p, detector, config.bin) &&
         !blocked(p, laser, occluders, occluder_top_z) && !blocked(p, detector, occluders, occluder_top_z);
}

}  // namespace

void append_scan(ScanData& into, ScanData&& more) {
  into.cloud.points_base_mm.insert(into.cloud.points_base_mm.end(), more.cloud.points_base_mm.begin(),
                                   more.cloud.points_base_mm.end());
  into.views.insert(into.views.end(), more.views.begin(), more.views.end());
  ScanReport& r = into.report;
  const ScanReport& m = more.report;
  r.profiles_in += m.profiles_in;
  r.profiles_used += m.profiles_used;
  r.profiles_outside_coverage += m.profiles_outside_coverage;
  r.profiles_malformed += m.profiles_malformed;
  r.profiles_duplicate += m.profiles_duplicate;
  r.counter_jumps_back += m.counter_jumps_back;
  r.lost_profiles += m.lost_profiles;
  r.gaps.insert(r.gaps.end(), m.gaps.begin(), m.gaps.end());
  r.points_in += m.points_in;
  r.points_invalid += m.points_invalid;
  r.points_floor += m.points_floor;
  r.points_outside_coverage += m.points_outside_coverage;
  r.points_out += m.points_out;
}

ScanData scan_passes(CellDevices& devices, const std::vector<int>& passes) {
  ScanData merged;
  for (std::size_t i = 0; i < passes.size(); ++i) {
    ScanData one = devices.scan_bin(passes[i]);
    if (i == 0) {
      merged = std::move(one);
    } else {
      append_scan(merged, std::move(one));
    }
  }
  return merged;
}

std::vector<int> next_recovery_passes(const std::vector<int>& scan_passes, const std::vector<int>& tried) {
  const auto in = [](const std::vector<int>& v, int pass) { return std::find(v.begin(), v.end(), pass) != v.end(); };
  for (int pass = 0; pass < kPassCount; ++pass) {
    if (!in(scan_passes, pass) && !in(tried, pass)) return {pass};
  }
  return {};
}

FloorCoverage floor_coverage(const CellConfig& config, const std::vector<int>& passes) {
  return floor_coverage(config, passes, {}, 0);
}

FloorCoverage floor_coverage(const CellConfig& config, const std::vector<int>& passes,
                             const std::vector<Cylinder>& occluders, double skip_mm) {
  const BinSpec& bin = config.bin;
  const double inset = 0.5 * config.pellet.diameter_mm;
  const double z = bin.floor_z_mm + 0.5 * config.pellet.diameter_mm;
  double top_z = -1e9;
  for (const Cylinder& c : occluders) top_z = std::max(top_z, c.center_mm.z() + half_extents(c).z() + kOccluderGrowMm);
  std::vector<PassGeometry> geometries;
  for (int pass : passes) geometries.push_back(geometry_of(config, pass));
  FloorCoverage out;
  for (double x = bin.x_min_mm + inset; x <= bin.x_max_mm - inset + 1e-9; x += kSampleStepMm) {
    for (double y = bin.y_min_mm + inset; y <= bin.y_max_mm - inset + 1e-9; y += kSampleStepMm) {
      const Eigen::Vector3d p(x, y, z);
      if (std::any_of(occluders.begin(), occluders.end(),
                      [&](const Cylinder& c) { return surface_distance(c, p) < skip_mm; })) {
        continue;
      }
      ++out.samples;
      if (std::none_of(geometries.begin(), geometries.end(),
                       [&](const PassGeometry& g) { return pass_sees(g, config, p, occluders, top_z); })) {
        out.unseen.push_back(p);
      }
    }
  }
  return out;
}

}  // namespace pelletcell::cell
