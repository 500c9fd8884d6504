#pragma once
// Geometric relations between detected pellets and the tool (internal to core/picking).
#include <Eigen/Core>
#include <vector>

#include "core/geometry/cylinder.h"

namespace pelletcell::picking {

// Surface samples of each pellet, computed once.
std::vector<std::vector<Eigen::Vector3d>> sample_all(const std::vector<Cylinder>& pellets, double spacing_mm);

// Smallest gap between two pellets' surfaces (<= 0 when they touch or overlap), from samples.
double surface_gap(const Cylinder& a, const std::vector<Eigen::Vector3d>& a_samples, const Cylinder& b,
                   const std::vector<Eigen::Vector3d>& b_samples);

// Smallest distance from any sample to the tool axis segment [p, p + approach * length], minus the
// tool radius: < 0 means the tool body intersects the pellet.
double tool_gap(const Eigen::Vector3d& p, const Eigen::Vector3d& approach, double length, double radius,
                const std::vector<Eigen::Vector3d>& samples);

// The pellets (indices into `pellets`, `samples` theirs) that carrying pellets[index] out along
// `approach` for `length` mm brings closer than `clearance`, or closer at all to one nearer than
// that already (less `tolerance`: a part may slide along a neighbour, not press into it).
std::vector<int> lift_hits(const std::vector<Cylinder>& pellets, const std::vector<std::vector<Eigen::Vector3d>>& samples,
                           int index, const Eigen::Vector3d& approach, double length, double clearance,
                           double tolerance);

}  // namespace pelletcell::picking
