#pragma once
// The cell walk behind pellet_exposure (included by exposure.h; not for direct use).
#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/geometry/cylinder_surface.h"

namespace pelletcell {

template <typename OnOccluded>
Exposure pellet_exposure(const HeightGrid& grid, const Cylinder& pellet, const ExposureParams& params,
                         OnOccluded&& on_occluded) {
  Exposure e;
  const double min_normal_z = std::cos(params.max_incidence_deg * std::numbers::pi / 180.0);
  const Eigen::Vector3d half = half_extents(pellet);
  const double c = grid.cell_mm();
  const int ix0 = std::max(0, static_cast<int>(std::floor((pellet.center_mm.x() - half.x() - grid.x0()) / c)));
  const int iy0 = std::max(0, static_cast<int>(std::floor((pellet.center_mm.y() - half.y() - grid.y0()) / c)));
  const int ix1 = std::min(grid.nx() - 1, static_cast<int>(std::floor((pellet.center_mm.x() + half.x() - grid.x0()) / c)));
  const int iy1 = std::min(grid.ny() - 1, static_cast<int>(std::floor((pellet.center_mm.y() + half.y() - grid.y0()) / c)));
  for (int iy = iy0; iy <= iy1; ++iy) {
    for (int ix = ix0; ix <= ix1; ++ix) {
      const int i = grid.index(ix, iy);
      const Eigen::Vector2d centre = grid.cell_center(i);
      const auto expected = top_hit(pellet, centre.x(), centre.y());
      if (!expected || expected->normal.z() < min_normal_z) continue;
      ++e.expected_cells;
      if (!grid.has_point(i)) {
        ++e.missing_cells;
        continue;
      }
      const Eigen::Vector3f& p = grid.point(i);
      // Compare at the measured point's own x, y: on steep mantle the height changes a lot
      // across one cell.
      const auto at_point = top_hit(pellet, p.x(), p.y());
      const double predicted = at_point ? at_point->z : expected->z;
      const double dz = p.z() - predicted;
      const double tol = params.match_tolerance_mm / std::max(0.2, (at_point ? at_point->normal.z() : 1.0));
      if (std::abs(dz) <= tol) {
        ++e.observed_cells;
      } else if (dz > 0) {
        ++e.occluded_cells;
        on_occluded(p);
      } else {
        ++e.see_through_cells;
      }
    }
  }
  return e;
}

}  // namespace pelletcell
