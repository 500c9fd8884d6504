#pragma once
// Nothing-pickable recovery for a lying or tilted pellet whose top-line mantle pick is refused
// because the tool path meets a bin wall (the top line's normal leans toward it): the cup on the
// same mantle, turned about the pellet axis toward the bin centre, where the normal is still
// within the cup's tilt limit and the tool path clears the walls and every other detected
// pellet. The cup seals on any mantle point (a cylinder is the same all round); the pose must be
// known (position along the axis observed). Pure geometry, no I/O.
#include <optional>
#include <vector>

#include "core/detection/detector.h"
#include "core/picking/pick_planner.h"

namespace pelletcell::cell {

struct TurnedPick {
  PickCandidate candidate;  // pick point on the mantle (middle of the axis), approach = its normal
  double turn_deg = 0;      // about the pellet axis from the top line
};

// The smallest turn (5 deg steps up to 60 deg, either way) that gives such a pick for detection
// `index`, or nothing (standing pellet, pose not known, no turn clears).
std::optional<TurnedPick> turned_mantle_pick(const std::vector<Detection>& detections, int index,
                                             const PickParams& params);

// Whether a tool cylinder (radius, length 80 mm or params.tool_length_mm) out from pick_point
// along approach keeps params.clearance_mm from the walls below their tops and from the other
// detections' surfaces. Exposed for tests.
bool tool_path_clear(const std::vector<Detection>& detections, int index, const Eigen::Vector3d& pick_point,
                     const Eigen::Vector3d& approach, const PickParams& params);

}  // namespace pelletcell::cell
