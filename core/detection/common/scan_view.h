#pragma once
// Could the scan have seen a point? The laser must reach it from its origin and the detector must
// see the lit spot, both past the bin walls and every surface in the height grid. Used to tell a
// shadow (no data, the point may be there) from free space (no data, nothing is there).
#include <Eigen/Core>
#include <vector>

#include "core/config/cell_config.h"
#include "core/detection/common/height_grid.h"
#include "core/detection/detector.h"

namespace pelletcell {

// True if some view's laser and detector segments from p pass above the grid's surfaces (within
// tolerance_mm) and inside the bin walls (tops at floor + wall_height) until they clear the wall
// tops. The point's own cell is not checked (it holds the surface in question, if any), so a
// surface straight above p is the caller's business (data above = occluded). With no views:
// true (nothing known says otherwise).
bool seen_from_any(const HeightGrid& grid, const BinSpec& bin, const std::vector<ScanView>& views,
                   const Eigen::Vector3d& p_base_mm, double tolerance_mm = 0.3);

}  // namespace pelletcell
