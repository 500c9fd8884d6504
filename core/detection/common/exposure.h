#pragma once
// How much of a pellet's surface that a top-down scanner could see is actually in the data.
// Expected: grid cells where the pellet's top surface faces up within the scanner's incidence
// limit. Observed: those where the measured surface matches the pellet's (within a tolerance).
// Occluded: something is measured above it. See-through: the data lies below where the pellet's
// surface would be, i.e. the pellet cannot be there.
#include "core/detection/common/height_grid.h"
#include "core/geometry/cylinder.h"

namespace pelletcell {

struct ExposureParams {
  double max_incidence_deg = 80;
  double match_tolerance_mm = 0.5;
};

struct Exposure {
  int expected_cells = 0;
  int observed_cells = 0;
  int occluded_cells = 0;
  int see_through_cells = 0;
  int missing_cells = 0;  // no data at all (shadow, dropout)
  double fraction() const { return expected_cells > 0 ? double(observed_cells) / expected_cells : 0.0; }
};

Exposure pellet_exposure(const HeightGrid& grid, const Cylinder& pellet, const ExposureParams& params = {});

// The same, and for every occluded cell its measured point (what lies above the pellet there),
// so a caller can tell which neighbour covers it.
template <typename OnOccluded>
Exposure pellet_exposure(const HeightGrid& grid, const Cylinder& pellet, const ExposureParams& params,
                         OnOccluded&& on_occluded);

}  // namespace pelletcell

#include "core/detection/common/exposure_impl.h"

namespace pelletcell {

}  // namespace pelletcell
