#pragma once
// Robust refinement of one pellet hypothesis (internal to the model method): iteratively
// re-weighted Gauss-Newton (Tukey) of the finite-cylinder surface distance of the grid points
// near the hypothesis, plus the radial distance of the outermost raw points of the top cap (its
// rim), over 5 DOF (centre, axis; radius and length fixed). When the top cap is not seen (lying
// pellets) the position along the axis comes from the mantle's extent and which of its ends are
// free (data drops away beyond them) rather than occluded.
#include "core/detection/common/exposure.h"
#include "core/detection/common/height_grid.h"
#include "core/detection/model/model_params.h"
#include "core/geometry/cylinder.h"

namespace pelletcell::model {

struct FitResult {
  Cylinder pose;
  double rms_mm = 0;
  int support_cells = 0;
  int support_points = 0;  // raw points in the support cells
  int rim_points = 0;
  double rim_rms_mm = 0;   // radial residual of the top cap's rim points (0 if too few)
  bool cap_seen = false;
  // Position along the axis when the top cap is not seen: it rests on a real end in the data (or
  // the full extent) when `axial_observed`; otherwise it is a guess within +- axial_uncertainty_mm.
  bool axial_observed = true;
  bool axial_guessed = false;  // placed from a shadowed end or the middle: may slide along the axis
  double axial_uncertainty_mm = 0;
  double run_lo_mm = 0, run_hi_mm = 0;  // the observed mantle run along the axis, from the centre
  bool run_own = false;  // the run is this pellet's surface alone (not continuing into a neighbour)
  Exposure exposure;
  double score = 0;
  bool plausible = false;  // passes support, residual and see-through checks
};

FitResult fit_pellet(const HeightGrid& grid, const Cylinder& initial, const ModelParams& params);

}  // namespace pelletcell::model
