#include "sim_hal/calibration/camera_laser_session_sim.h"

#include <cmath>
#include <random>

#include "core/common/error.h"

namespace pelletcell {

SimulatedCameraLaserSession simulate_camera_laser_session(const KukaFrame& T_base_camera_k,
                                                          const KukaFrame& true_T_flange_sensor,
                                                          const CameraLaserSessionPlan& plan,
                                                          std::uint64_t seed) {
  if (plan.views < 0 || !(plan.lateral_mm >= 0) || !(plan.max_view_tilt_deg >= 0 && plan.max_view_tilt_deg < 80) ||
      !(plan.flange_error_mm >= 0) || !(plan.flange_error_deg >= 0))
    throw ConfigError("camera-laser session plan: needs views >= 0, tilt 0..80 deg, spreads and errors >= 0");
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1), u01(0, 1);
  std::normal_distribution<double> g(0, 1);
  auto gauss3 = [&](double s) { return Eigen::Vector3d(s * g(rng), s * g(rng), s * g(rng)); };
  const Eigen::Isometry3d T_base_camera = to_isometry(T_base_camera_k);
  const Eigen::Isometry3d T_flange_sensor = to_isometry(true_T_flange_sensor);
  const Eigen::Matrix3d down = Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const double mid_range = (plan.board.min_range_mm + plan.board.max_range_mm) / 2;
  LaserBoardPlan one = plan.board;
  one.views = 1;

  SimulatedCameraLaserSession out;
  out.session.T_base_camera = T_base_camera_k;
  out.session.true_T_flange_sensor = true_T_flange_sensor;
  for (int k = 0; k < plan.views; ++k) {
    const double tilt = deg_to_rad(plan.max_view_tilt_deg * std::sqrt(u01(rng)));
    const double az = kPi * u(rng), turn = kPi * u(rng);
    Eigen::Isometry3d T_base_sensor = Eigen::Isometry3d::Identity();
    T_base_sensor.linear() = Eigen::AngleAxisd(tilt, Eigen::Vector3d(std::cos(az), std::sin(az), 0)).toRotationMatrix() *
                             down * Eigen::AngleAxisd(turn, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    const Eigen::Vector3d aim =
        plan.board_centre_base_mm + Eigen::Vector3d(plan.lateral_mm * u(rng), plan.lateral_mm * u(rng), 0);
    T_base_sensor.translation() = aim - mid_range * T_base_sensor.linear().col(2);
    const Eigen::Isometry3d T_base_flange = T_base_sensor * T_flange_sensor.inverse();
    const Eigen::Isometry3d T_camera_sensor = T_base_camera.inverse() * T_base_sensor;
    // One board per pose, its own seed: its tilt against the line and the camera's error.
    const auto board = simulate_laser_board_views(T_camera_sensor, one, seed * 1000003 + static_cast<std::uint64_t>(k)).front();

    Eigen::Isometry3d E = Eigen::Isometry3d::Identity();
    const Eigen::Vector3d rot = gauss3(deg_to_rad(plan.flange_error_deg));
    if (rot.norm() > 0) E.linear() = Eigen::AngleAxisd(rot.norm(), rot.normalized()).toRotationMatrix();
    E.translation() = gauss3(plan.flange_error_mm);

    CameraLaserSessionView v;
    v.T_base_flange = to_kuka(T_base_flange * E);  // error about the flange origin
    v.T_camera_board = to_kuka(board.T_A_board_measured);
    v.p_sensor_mm = board.view.p_sensor_mm;
    out.session.views.push_back(std::move(v));
    out.T_base_flange.push_back(T_base_flange);
  }
  return out;
}

}  // namespace pelletcell
