#include "sim_hal/calibration/camera_laser_sim.h"

#include <cmath>
#include <random>

#include "core/common/error.h"
#include "core/geometry/kuka.h"

namespace pelletcell {

std::vector<SimulatedLaserBoardView> simulate_laser_board_views(const Eigen::Isometry3d& T_A_sensor,
                                                                const LaserBoardPlan& plan,
                                                                std::uint64_t seed) {
  if (plan.views < 0 || plan.rays < 2 || !(plan.max_range_mm >= plan.min_range_mm) || !(plan.noise_mm >= 0))
    throw ConfigError("laser board plan: needs views >= 0, rays >= 2, an ordered range, noise >= 0");
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1), u01(0, 1);
  std::normal_distribution<double> g(0, 1);
  std::vector<SimulatedLaserBoardView> out;
  // Board facing the sensor: board z against sensor z.
  const Eigen::Matrix3d R_facing = Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitX()).toRotationMatrix();
  for (int k = 0; k < plan.views; ++k) {
    const double tilt = deg_to_rad(plan.max_tilt_deg * std::sqrt(u01(rng)));
    const double az = kPi * u(rng), turn = kPi * u(rng);
    const double range = plan.min_range_mm + (plan.max_range_mm - plan.min_range_mm) * u01(rng);
    Eigen::Isometry3d T_sensor_board = Eigen::Isometry3d::Identity();
    T_sensor_board.linear() = R_facing *
                              Eigen::AngleAxisd(tilt, Eigen::Vector3d(std::cos(az), std::sin(az), 0)).toRotationMatrix() *
                              Eigen::AngleAxisd(turn, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    // The line crosses the board off its centre too.
    T_sensor_board.translation() = Eigen::Vector3d(0, 0.3 * plan.half_y_mm * u(rng), range);
    SimulatedLaserBoardView v;
    v.T_A_board = T_A_sensor * T_sensor_board;
    // Laser points: rays in the sensor x-z plane onto the board plane, inside the board.
    const Eigen::Isometry3d T_board_sensor = T_sensor_board.inverse();
    for (int i = 0; i < plan.rays; ++i) {
      const double ang = deg_to_rad(plan.fan_half_angle_deg) * (2.0 * i / (plan.rays - 1) - 1);
      const Eigen::Vector3d dir(std::sin(ang), 0, std::cos(ang));
      const Eigen::Vector3d o_b = T_board_sensor.translation(), d_b = T_board_sensor.linear() * dir;
      if (std::abs(d_b.z()) < 1e-9) continue;
      const double t = -o_b.z() / d_b.z();
      if (t <= 0) continue;
      const Eigen::Vector3d hit_b = o_b + t * d_b;
      if (std::abs(hit_b.x()) > plan.half_x_mm || std::abs(hit_b.y()) > plan.half_y_mm) continue;
      Eigen::Vector3d p = (t + plan.noise_mm * g(rng)) * dir;
      if (p.z() < plan.z_min_mm || p.z() > plan.z_max_mm) continue;
      p.y() = 0;
      v.view.p_sensor_mm.push_back(p);
    }
    // The plane as the camera measures it.
    Eigen::Isometry3d T_meas = v.T_A_board;
    if (plan.plane_error_deg > 0) {
      const Eigen::Vector3d w(g(rng), g(rng), 0);  // tilt about in-plane axes of the board
      T_meas.linear() = T_meas.linear() *
                        Eigen::AngleAxisd(deg_to_rad(plan.plane_error_deg) * w.norm(), w.normalized()).toRotationMatrix();
    }
    T_meas.translation() += plan.plane_error_mm * g(rng) * T_meas.linear().col(2);
    v.T_A_board_measured = T_meas;
    board_plane(T_meas, v.view.n_A, v.view.d_A_mm);
    out.push_back(std::move(v));
  }
  return out;
}

}  // namespace pelletcell
