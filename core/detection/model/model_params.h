#pragma once
// Internal tuning of the model method, derived from the pellet size (internal header).
#include <vector>

#include "core/detection/detector.h"

namespace pelletcell::model {

struct ModelParams {
  double radius_mm = 6, length_mm = 16;
  double cell_mm = 0.5;
  int normal_window_cells = 2;
  int variation_step_cells = 2;
  double max_incidence_deg = 80;      // surfaces steeper than this are not in a top-down scan
  double rim_bias_mm = 0.03;          // outermost raw point of a cap lies this far inside the rim
  double support_tolerance_mm = 0.4;  // a point is explained by a pellet within this distance
  int min_support_cells = 25;
  double max_fit_rms_mm = 0.25;
  double max_see_through_share = 0.12;
  double max_penetration_mm = 1.0;    // between two accepted pellets
  BinSpec bin;
  std::vector<ScanView> views;        // empty: shadows are guessed from walls and taller neighbours
};

// cell_mm 0: about 24 cells across a pellet (0.25..0.5 mm).
ModelParams derive_params(const DetectionParams& in, double point_spacing_mm, double cell_mm = 0);

}  // namespace pelletcell::model
