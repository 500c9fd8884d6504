#include "core/detection/common/scan_view.h"

#include <algorithm>
#include <cmath>

namespace pelletcell {

ScanView scan_view_from_pose(const Eigen::Isometry3d& T_base_sensor, const Eigen::Vector3d& p_sensor_detector_mm,
                             const Eigen::Vector3d& sweep_direction_base) {
  ScanView v;
  v.laser_origin_mm = T_base_sensor.translation();
  v.sweep_direction = sweep_direction_base.normalized();
  v.detector_offset_mm = T_base_sensor.linear() * p_sensor_detector_mm;
  return v;
}

namespace {

// March from p towards target in steps of one cell until the segment rises above the wall tops.
bool segment_clear(const HeightGrid& grid, const BinSpec& bin, const Eigen::Vector3d& p, const Eigen::Vector3d& target,
                   double tolerance_mm) {
  const Eigen::Vector3d d = target - p;
  const double horizontal = std::hypot(d.x(), d.y());
  if (!(d.z() > 0)) return false;  // the viewpoint must be above the point
  const bool walls = bin.wall_height_mm > 0 && bin.x_min_mm < bin.x_max_mm && bin.y_min_mm < bin.y_max_mm;
  const double wall_top = bin.floor_z_mm + bin.wall_height_mm;
  if (horizontal < 1e-9) return true;
  // From one cell out: the point's own cell holds the surface being asked about, if any.
  const double step = grid.cell_mm();
  for (double s = step; s < horizontal; s += step) {
    const Eigen::Vector3d q = p + d * (s / horizontal);
    if (walls && q.z() > wall_top) return true;
    if (walls && (q.x() < bin.x_min_mm || q.x() > bin.x_max_mm || q.y() < bin.y_min_mm || q.y() > bin.y_max_mm)) {
      return false;  // through a wall below its top
    }
    const auto cell = grid.cell_at(q.x(), q.y());
    if (cell && grid.is_object(*cell) && grid.point(*cell).z() > q.z() + tolerance_mm) return false;
    if (!walls && q.z() > p.z() + 100) return true;
  }
  return true;
}

}  // namespace

bool seen_from_any(const HeightGrid& grid, const BinSpec& bin, const std::vector<ScanView>& views,
                   const Eigen::Vector3d& p_base_mm, double tolerance_mm) {
  if (views.empty()) return true;
  for (const ScanView& v : views) {
    // The profile that lit p had its laser plane through p.
    const Eigen::Vector3d origin = v.laser_origin_mm + (p_base_mm - v.laser_origin_mm).dot(v.sweep_direction) * v.sweep_direction;
    if (segment_clear(grid, bin, p_base_mm, origin, tolerance_mm) &&
        segment_clear(grid, bin, p_base_mm, origin + v.detector_offset_mm, tolerance_mm)) {
      return true;
    }
  }
  return false;
}

}  // namespace pelletcell
