#pragma once
// The faces one pellet offers the suction cup, judged on that pellet alone: cap and mantle (turned
// about the axis too), whether the cup seals there, the bin walls, and what the detection's pose
// is known well enough for. Neighbours come later (candidates.h). Internal to core/picking.
#include <Eigen/Core>
#include <string>

#include "core/geometry/cylinder.h"
#include "core/picking/pick_planner.h"

namespace pelletcell::picking {

double tilt_from_vertical_deg(const Eigen::Vector3d& n);

struct Face {
  Eigen::Vector3d point, approach;
  bool on_cap;
  std::string problem;      // empty if the cup fits on this face
  double axial_slack = 0;   // the pellet may sit this far either way along its axis
  double turn_deg = 0;      // a mantle face turned about the axis from the top line
};

Face cap_face(const Cylinder& c, const PickParams& p);
Face mantle_face(const Cylinder& c, const PickParams& p, double turn_deg = 0);

// The detection's position along its axis is not in the data or too uncertain to pick by.
bool axial_guessed(const Detection& d, const PickParams& p);

// A guessed pellet's cap is wherever its end really is: unknown. Its mantle face moves onto the
// observed stretch when the cup fits there, and then seals wherever the pellet is.
void place_on_observed_run(Face& f, const Detection& d, const PickParams& p);

// Distance the tool path keeps from the bin walls (horizontal), up to the wall top. A turned face
// leans further: its path counts until the tool's rim (not its axis) is above the wall top.
double wall_gap(const Face& f, double tool_r, const PickParams& p);

// Why the detection's fit is too weak to pick by; empty when it is good enough.
std::string fit_problem(const Detection& d, const PickParams& p);

// The space a detection may really take: a guessed one is lengthened by its slack both ways.
Cylinder possible_extent(const Detection& d, const PickParams& p);

}  // namespace pelletcell::picking
