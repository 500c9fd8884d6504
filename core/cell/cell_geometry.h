#pragma once
// The poses of the pick sequence, as pure functions: the cup on a face (cup z = -approach, turned
// about its axis as little as possible from where it is), the retry points on a face, the held
// part in cup coordinates and the pose that puts it upright over a tube mouth.
#include <Eigen/Geometry>
#include <optional>
#include <vector>

#include "core/config/cell_config.h"
#include "core/detection/detector.h"
#include "core/picking/pick_planner.h"

namespace pelletcell::cell {

// The rotation nearest to R_current (smallest angle) whose z column is z_goal (unit).
Eigen::Matrix3d nearest_rotation_with_z(const Eigen::Matrix3d& R_current, const Eigen::Vector3d& z_goal);

// Cup centre at p_base, cup z = -approach, rotation about the cup axis nearest to R_current.
Eigen::Isometry3d cup_on_face(const Eigen::Vector3d& p_base, const Eigen::Vector3d& approach,
                              const Eigen::Matrix3d& R_current);

// The cup pose for a pick at p_base with cup z = -approach. A round cup may turn freely about its
// axis; for a pellet that will be turned upright later (axis far from vertical) the turn is
// chosen so that the pellet axis, seen from the RSI start orientation R_base_tcp_start, lies
// across base x: tipping it upright over the tube is then a turn about base x (correction C),
// never about base y, where the correction's B reaches 90 deg, KUKA's ABC singularity (A and C
// swing and run into the per-component correction limits); of the two such turns the one nearer
// R_base_tcp_start. Otherwise the turn nearest to R_current. pellet_axis_base: the detection's
// axis.
Eigen::Isometry3d cup_for_pick(const Eigen::Vector3d& p_base, const Eigen::Vector3d& approach,
                               const Eigen::Vector3d& pellet_axis_base, const Eigen::Matrix3d& R_current,
                               const Eigen::Matrix3d& R_base_tcp_start);

// Pick points for attempts 1..max_attempts: the planned point, then shifted by +-k * shift_mm
// along the face (a mantle: along the pellet axis, where the cup stays on the top line; a cap:
// across it), alternating sides, never the same point twice.
std::vector<Eigen::Vector3d> attempt_points(const PickCandidate& pick, const Detection& detection,
                                            int max_attempts, double shift_mm);

// The held pellet in cup TCP coordinates.
struct HeldPart {
  Eigen::Vector3d center_tcp_mm = Eigen::Vector3d::Zero();
  Eigen::Vector3d axis_tcp = Eigen::Vector3d::UnitZ();
};
HeldPart held_part(const Eigen::Isometry3d& T_base_tcp, const Eigen::Vector3d& center_base_mm,
                   const Eigen::Vector3d& axis_base);

// The cup pose that holds the part with its axis vertical, its lowest point release_height_mm
// above the mouth and centred on it; the rotation nearest to R_current that does so (for a cap
// pick: the cup pointing straight down).
Eigen::Isometry3d release_pose(const HeldPart& part, const Eigen::Matrix3d& R_current,
                               const Eigen::Vector3d& mouth_base_mm, double pellet_length_mm,
                               double release_height_mm);

// What the robot can reach with the cup: the flange (cup pose times T_flange_tcp^-1) inside the
// workspace box and within the total correction limits of the RSI start pose, as the motion
// layer checks them (core/motion/limits.h).
struct Reach {
  Eigen::Isometry3d T_flange_tcp = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d T_base_flange_rsi_start = Eigen::Isometry3d::Identity();
  WorkspaceBox workspace;
  double max_correction_mm = 800;
  double max_correction_deg = 60;
  double margin_mm = 2;   // stay this far inside the box
  double margin_deg = 1;  // and this far inside the angle limit
  double max_correction_b_deg = 75;  // |B| of the correction, away from the ABC singularity
};
Reach reach_from_config(const CellConfig& config);
// Empty when reachable, else what is exceeded (e.g. "flange x 829.6 outside the workspace").
std::string unreachable_because(const Eigen::Isometry3d& T_base_tcp, const Reach& reach);

// Among the poses that hold the part upright over the mouth (the cup first turned about the
// vertical, then the part tipped upright with either end down, then turned about the vertical
// through the part; 10 and 30 deg steps), the one nearest to R_current for which it, the same
// pose raised to above_z_mm and the rotation path from R_current (at above_z_mm) are reachable.
// Empty when none is.
std::optional<Eigen::Isometry3d> reachable_release_pose(const HeldPart& part, const Eigen::Matrix3d& R_current,
                                                        const Eigen::Vector3d& mouth_base_mm, double pellet_length_mm,
                                                        double release_height_mm, double above_z_mm,
                                                        const Reach& reach);

// Angle between two rotations, degrees.
double rotation_angle_deg(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b);

}  // namespace pelletcell::cell
