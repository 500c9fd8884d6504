#pragma once
// "Picking this batch empties the bin", proved from the scan that planned it, so the scan that
// would only show an empty bin is not needed (docs/cell-controller.md, "Empty without the
// confirming scan"). The proof is about the scan; the controller adds what only the picks can
// tell (every pick of the batch made at its first attempt, inserted, nothing dropped).
// Pure geometry, no I/O.
#include <string>
#include <vector>

#include "core/cloud/point_cloud.h"
#include "core/config/cell_config.h"
#include "core/detection/detector.h"
#include "core/picking/pick_planner.h"

namespace pelletcell::cell {

// The tolerances of the argument (the doc derives them from the pellet's size).
struct EmptyProofLimits {
  double rest_tolerance_mm = 1.0;     // lowest point of a pellet above the floor
  double level_tolerance_deg = 3.0;   // axis from horizontal (lying) or vertical (standing)
  double explained_mm = 1.0;          // a point this close to a detection's surface is its
  int max_unexplained_cells = 0;      // 1 mm cells with >= 3 unexplained points above the floor
};

struct EmptyProof {
  bool holds = false;
  std::string why;  // holds: the figures of the argument; else the first condition that failed
};

// Whether nothing but the batch is in the bin: the batch is every detection; each rests on the
// floor, level or upright (nothing can lie beneath it); every point above the floor inside the
// walls lies on a detection's surface; and every place another pellet's axis could pass at half
// a pellet's diameter above the floor (2 mm grid, inset by the radius from the walls, farther than
// the radius from every detection less the grid's half diagonal) is seen by some pass with the
// laser and the detector past the walls and the detections (floor_coverage with occluders).
EmptyProof empty_once_picked(const CellConfig& config, const PointCloud& cloud,
                             const std::vector<Detection>& detections, const std::vector<int>& batch,
                             const std::vector<int>& passes, const EmptyProofLimits& limits = {});

// Whether no pick of plan's batch can have moved detection k: its surface more than 2 mm from every
// other batch pellet and every batch pick's tool path. Else false, and *why (if given) says which.
bool untouched_by_batch(const std::vector<Detection>& detections, const PickPlan& plan, int k,
                        const PickParams& params, std::string* why = nullptr);

// The same proof for a batch that leaves pellets the cup can never take: each detection not in the
// batch is tilted so that no face of it comes within params.cup_max_tilt_deg (+ 2 deg) of
// vertical (a property of its pose: no view changes it), and no pick of the batch can have moved
// it (its surface more than 2 mm from every batch pellet and every batch pick's tool path). Then
// the scan after the batch would show exactly those again, and so would every recovery view.
EmptyProof only_unpickable_left(const CellConfig& config, const PickParams& params, const PointCloud& cloud,
                                const std::vector<Detection>& detections, const PickPlan& plan,
                                const std::vector<int>& passes, const EmptyProofLimits& limits = {});

}  // namespace pelletcell::cell
