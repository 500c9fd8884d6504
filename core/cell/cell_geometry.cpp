// Pose arithmetic of the pick sequence (see cell_geometry.h).
#include "core/cell/cell_geometry.h"

#include <cmath>
#include <numbers>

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

double rotation_angle_deg(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle() * 180.0 / std::numbers::pi;
}

}  // namespace pelletcell::cell
