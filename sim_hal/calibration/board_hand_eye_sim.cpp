#include "sim_hal/calibration/board_hand_eye_sim.h"

#include <random>

#include "core/common/error.h"
#include "core/geometry/kuka.h"

namespace pelletcell {

SimulatedBoardHandEye simulate_board_hand_eye(const sim::CameraModel& camera, const CheckerboardTarget& board,
                                              const BoardViewPlan& plan,
                                              const Eigen::Isometry3d& true_T_flange_board,
                                              const BoardHandEyeErrors& e, std::uint64_t seed) {
  if (!(e.camera_mm >= 0 && e.camera_deg >= 0 && e.robot_mm >= 0 && e.robot_deg >= 0))
    throw ConfigError("board hand-eye simulation: errors must be >= 0");
  // Its own stream for the errors: the views are plan_board_views' for the same seed.
  std::mt19937_64 rng(seed * 7919 + 17);
  std::normal_distribution<double> g(0, 1);
  auto perturbation = [&](double mm, double deg) {
    const Eigen::Vector3d w(g(rng), g(rng), g(rng)), t(g(rng), g(rng), g(rng));
    Eigen::Isometry3d E = Eigen::Isometry3d::Identity();
    const Eigen::Vector3d rot = deg_to_rad(deg) * w;
    if (rot.norm() > 0) E.linear() = Eigen::AngleAxisd(rot.norm(), rot.normalized()).toRotationMatrix();
    E.translation() = mm * t;
    return E;
  };
  SimulatedBoardHandEye out;
  const Eigen::Isometry3d T_camera_base = camera.T_base_camera.inverse();
  const Eigen::Isometry3d T_board_flange = true_T_flange_board.inverse();
  for (const auto& T_base_board : plan_board_views(camera, board, plan, seed)) {
    out.T_base_board.push_back(T_base_board);
    out.T_base_flange.push_back(T_base_board * T_board_flange * perturbation(e.robot_mm, e.robot_deg));
    out.T_camera_board.push_back(T_camera_base * T_base_board * perturbation(e.camera_mm, e.camera_deg));
  }
  return out;
}

}  // namespace pelletcell
