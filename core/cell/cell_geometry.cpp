// Pose arithmetic of the pick sequence (see cell_geometry.h).
#include "core/cell/cell_geometry.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>

#include "core/geometry/kuka.h"
#include "core/motion/correction.h"

namespace pelletcell::cell {

Eigen::Matrix3d nearest_rotation_with_z(const Eigen::Matrix3d& R_current, const Eigen::Vector3d& z_goal) {
  const Eigen::Quaterniond turn = Eigen::Quaterniond::FromTwoVectors(R_current.col(2), z_goal.normalized());
  Eigen::Matrix3d R = turn.toRotationMatrix() * R_current;
  // Re-orthonormalise so a long chain of moves does not accumulate drift.
  const Eigen::Vector3d z = z_goal.normalized();
  const Eigen::Vector3d x = (R.col(0) - R.col(0).dot(z) * z).normalized();
  R.col(0) = x;
  R.col(1) = z.cross(x);
  R.col(2) = z;
  return R;
}

Eigen::Isometry3d cup_on_face(const Eigen::Vector3d& p_base, const Eigen::Vector3d& approach,
                              const Eigen::Matrix3d& R_current) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = nearest_rotation_with_z(R_current, -approach);
  T.translation() = p_base;
  return T;
}

Eigen::Isometry3d cup_for_pick(const Eigen::Vector3d& p_base, const Eigen::Vector3d& approach,
                               const Eigen::Vector3d& pellet_axis_base, const Eigen::Matrix3d& R_current,
                               const Eigen::Matrix3d& R_base_tcp_start) {
  const Eigen::Isometry3d T_nearest = cup_on_face(p_base, approach, R_current);
  const Eigen::Vector3d axis = pellet_axis_base.normalized();
  if (std::abs(axis.z()) > std::cos(deg_to_rad(30))) return T_nearest;  // stays near upright: no tipping
  const Eigen::Vector3d z_cup = T_nearest.linear().col(2);
  std::optional<Eigen::Isometry3d> best;
  double best_turn = 0, best_across = 0;
  for (int step = 0; step < 360; ++step) {
    Eigen::Isometry3d T = T_nearest;
    T.linear() = Eigen::AngleAxisd(deg_to_rad(step), z_cup).toRotationMatrix() * T_nearest.linear();
    // The pellet axis in cup coordinates, shown in the start orientation: its x share decides
    // how much of the upright turn is about base y.
    const Eigen::Vector3d axis_at_start = R_base_tcp_start * (T.linear().transpose() * axis);
    const double across = std::abs(axis_at_start.x());
    // Of the two turns that do it (half a turn apart), the one nearer the start orientation keeps
    // the correction's A small (and the flange on the same side of the cup).
    const double turn = rotation_angle_deg(R_base_tcp_start, T.linear());
    if (!best || across < best_across - 1e-3 || (std::abs(across - best_across) <= 1e-3 && turn < best_turn)) {
      best = T;
      best_turn = turn;
      best_across = across;
    }
  }
  return *best;
}

std::vector<Eigen::Vector3d> attempt_points(const PickCandidate& pick, const Detection& detection,
                                            int max_attempts, double shift_mm) {
  const Eigen::Vector3d n = pick.approach.normalized();
  Eigen::Vector3d along = pick.on_cap ? n.unitOrthogonal() : detection.pose.axis;
  along -= along.dot(n) * n;  // stay in the face's tangent plane
  if (along.norm() < 1e-9) along = n.unitOrthogonal();
  along.normalize();
  std::vector<Eigen::Vector3d> points;
  for (int attempt = 0; attempt < max_attempts; ++attempt) {
    const int step = (attempt + 1) / 2;                // 0, 1, 1, 2, 2, ...
    const double side = attempt % 2 == 1 ? 1.0 : -1.0;  // +, -, +, - ...
    points.push_back(pick.pick_point_mm + side * step * shift_mm * along);
  }
  return points;
}

HeldPart held_part(const Eigen::Isometry3d& T_base_tcp, const Eigen::Vector3d& center_base_mm,
                   const Eigen::Vector3d& axis_base) {
  const Eigen::Matrix3d Rt = T_base_tcp.linear().transpose();
  return {Rt * (center_base_mm - T_base_tcp.translation()), (Rt * axis_base).normalized()};
}

Eigen::Isometry3d release_pose(const HeldPart& part, const Eigen::Matrix3d& R_current,
                               const Eigen::Vector3d& mouth_base_mm, double pellet_length_mm,
                               double release_height_mm) {
  const Eigen::Vector3d axis_now = R_current * part.axis_tcp;
  const Eigen::Vector3d up(0, 0, axis_now.z() >= 0 ? 1.0 : -1.0);
  const Eigen::Matrix3d R = Eigen::Quaterniond::FromTwoVectors(axis_now, up).toRotationMatrix() * R_current;
  const Eigen::Vector3d center = mouth_base_mm + Eigen::Vector3d(0, 0, 0.5 * pellet_length_mm + release_height_mm);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Quaterniond(R).normalized().toRotationMatrix();
  T.translation() = center - T.linear() * part.center_tcp_mm;
  return T;
}

Reach reach_from_config(const CellConfig& config) {
  Reach reach;
  reach.T_flange_tcp = to_isometry(config.gripper.T_flange_tcp);
  reach.T_base_flange_rsi_start = to_isometry(config.robot.rsi_start);
  reach.workspace = config.robot.workspace;
  reach.max_correction_mm = config.robot.max_correction_mm;
  reach.max_correction_deg = config.robot.max_correction_deg;
  return reach;
}

namespace {
std::string outside(const char* axis, double value, double lo, double hi) {
  char text[160];
  std::snprintf(text, sizeof text, "flange %s %.1f outside the workspace [%.1f, %.1f]", axis, value, lo, hi);
  return text;
}
}  // namespace

std::string unreachable_because(const Eigen::Isometry3d& T_base_tcp, const Reach& reach) {
  const Eigen::Isometry3d T_base_flange = T_base_tcp * reach.T_flange_tcp.inverse();
  const Eigen::Vector3d p = T_base_flange.translation();
  const WorkspaceBox& w = reach.workspace;
  const double m = reach.margin_mm;
  if (p.x() < w.x_min_mm + m || p.x() > w.x_max_mm - m) return outside("x", p.x(), w.x_min_mm, w.x_max_mm);
  if (p.y() < w.y_min_mm + m || p.y() > w.y_max_mm - m) return outside("y", p.y(), w.y_min_mm, w.y_max_mm);
  if (p.z() < w.z_min_mm + m || p.z() > w.z_max_mm - m) return outside("z", p.z(), w.z_min_mm, w.z_max_mm);
  const double offset_mm = (p - reach.T_base_flange_rsi_start.translation()).norm();
  if (offset_mm > reach.max_correction_mm - m) {
    return "correction " + std::to_string(static_cast<int>(std::lround(offset_mm))) +
           " mm from the RSI start (robot.max_correction " +
           std::to_string(static_cast<int>(std::lround(reach.max_correction_mm))) + ")";
  }
  const double turn_deg = rotation_angle_deg(reach.T_base_flange_rsi_start.linear(), T_base_flange.linear());
  // The controller's RSI context limits each of A, B, C of the correction, not only the angle.
  const KukaFrame correction = correction_between(reach.T_base_flange_rsi_start, T_base_flange);
  const double abc_max_deg =
      std::max({std::abs(correction.a_deg), std::abs(correction.b_deg), std::abs(correction.c_deg)});
  // Near B = +-90 (KUKA's ABC singularity) A and C swing while the tool turns smoothly and run
  // into the per-component correction limits; cup_for_pick keeps upright turns away from it.
  if (std::abs(correction.b_deg) > reach.max_correction_b_deg) {
    return "correction B " + std::to_string(static_cast<int>(std::lround(correction.b_deg))) +
           " deg near the ABC singularity (at most " +
           std::to_string(static_cast<int>(std::lround(reach.max_correction_b_deg))) + ")";
  }

  if (std::max(turn_deg, abc_max_deg) > reach.max_correction_deg - reach.margin_deg) {
    return "turn " + std::to_string(static_cast<int>(std::lround(std::max(turn_deg, abc_max_deg)))) +
           " deg from the RSI start (robot.max_correction_angle " +
           std::to_string(static_cast<int>(std::lround(reach.max_correction_deg))) + ")";
  }
  return {};
}

namespace {
// The slerp from R_from to R_to (what a linear move does) keeps every correction reachable.
bool rotation_path_reachable(const Eigen::Isometry3d& T_base_tcp_from, const Eigen::Matrix3d& R_to, const Reach& reach) {
  const Eigen::Quaterniond q_from(T_base_tcp_from.linear()), q_to(R_to);
  constexpr int kSamples = 12;
  for (int k = 1; k < kSamples; ++k) {
    Eigen::Isometry3d T = T_base_tcp_from;
    T.linear() = q_from.slerp(static_cast<double>(k) / kSamples, q_to).toRotationMatrix();
    if (!unreachable_because(T, reach).empty()) return false;
  }
  return true;
}
}  // namespace

std::optional<Eigen::Isometry3d> reachable_release_pose(const HeldPart& part, const Eigen::Matrix3d& R_current,
                                                        const Eigen::Vector3d& mouth_base_mm, double pellet_length_mm,
                                                        double release_height_mm, double above_z_mm,
                                                        const Reach& reach) {
  std::optional<Eigen::Isometry3d> best;
  double best_turn_deg = 0;
  // Where the move to the release starts: the current rotation (the controller is at transfer
  // height when it asks); its position only matters for the workspace, which is convex.
  Eigen::Isometry3d T_from = Eigen::Isometry3d::Identity();
  T_from.linear() = R_current;
  T_from.translation() = mouth_base_mm;
  T_from.translation().z() = above_z_mm;
  const Eigen::Vector3d axis_now = R_current * part.axis_tcp;
  for (int spin_step = 0; spin_step < 36; ++spin_step) {
    // First a turn of the cup about the vertical (it points down when this matters: the held
    // axis horizontal), which decides about which base axis the part is then tipped upright.
    const Eigen::Matrix3d R_spin =
        Eigen::AngleAxisd(spin_step * 10.0 * std::numbers::pi / 180.0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    for (const double end : {1.0, -1.0}) {
      const Eigen::Matrix3d R_upright =
          Eigen::Quaterniond::FromTwoVectors(R_spin * axis_now, Eigen::Vector3d(0, 0, end)).toRotationMatrix() *
          R_spin * R_current;
      for (int yaw_step = 0; yaw_step < 36; yaw_step += 3) {
        // Then any turn about the vertical through the part: its axis stays vertical.
        const Eigen::Matrix3d R =
            Eigen::AngleAxisd(yaw_step * 10.0 * std::numbers::pi / 180.0, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
            R_upright;
        const double turn_deg = rotation_angle_deg(R_current, R);
        if (best && turn_deg >= best_turn_deg) continue;
        // release_pose of an upright rotation keeps the rotation and centres the part.
        const Eigen::Isometry3d T = release_pose(part, R, mouth_base_mm, pellet_length_mm, release_height_mm);
        Eigen::Isometry3d T_above = T;
        T_above.translation().z() = std::max(above_z_mm, T.translation().z());
        if (!unreachable_because(T, reach).empty() || !unreachable_because(T_above, reach).empty()) continue;
        if (!rotation_path_reachable(T_from, R, reach)) continue;
        best = T;
        best_turn_deg = turn_deg;
      }
    }
  }
  return best;
}

double rotation_angle_deg(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle() * 180.0 / std::numbers::pi;
}

}  // namespace pelletcell::cell
