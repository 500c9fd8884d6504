#include "sim_hal/calibration/camera_session_sim.h"

#include <cmath>
#include <random>

#include "core/common/error.h"
#include "core/geometry/kuka.h"

namespace pelletcell {

std::vector<Eigen::Isometry3d> plan_board_views(const sim::CameraModel& camera,
                                                const CheckerboardTarget& b,
                                                const BoardViewPlan& plan, std::uint64_t seed) {
  if (plan.views < 0 || !(plan.min_distance_mm > 0) || plan.max_distance_mm < plan.min_distance_mm ||
      plan.max_tilt_deg < plan.min_tilt_deg)
    throw ConfigError("board view plan: needs views >= 0 and ordered distance and tilt ranges");
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1), u01(0, 1);
  const Eigen::Vector3d half(b.square_mm * (b.inner_cols - 1) / 2, b.square_mm * (b.inner_rows - 1) / 2, 0);
  const Eigen::Matrix3d R_cam = camera.T_base_camera.linear();
  // Board facing the camera: board z against the camera's optical axis, board x along camera x.
  const Eigen::Matrix3d R_facing = R_cam * Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitX()).toRotationMatrix();
  std::vector<Eigen::Isometry3d> out;
  for (int attempt = 0; static_cast<int>(out.size()) < plan.views; ++attempt) {
    if (attempt > 1000 * (plan.views + 1))
      throw ConfigError("board view plan: the board does not fit the picture at these distances");
    const double tilt = deg_to_rad(plan.min_tilt_deg + (plan.max_tilt_deg - plan.min_tilt_deg) * u01(rng));
    const double az = kPi * u(rng), turn = deg_to_rad(plan.max_turn_deg * u(rng));
    const double d = plan.min_distance_mm + (plan.max_distance_mm - plan.min_distance_mm) * u01(rng);
    const Eigen::Vector3d centre_cam(plan.lateral_mm * u(rng), plan.lateral_mm * u(rng), d);
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = R_facing *
                 Eigen::AngleAxisd(tilt, Eigen::Vector3d(std::cos(az), std::sin(az), 0)).toRotationMatrix() *
                 Eigen::AngleAxisd(turn, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    T.translation() = camera.T_base_camera * centre_cam - T.linear() * half;
    const double m = b.square_mm * (1 + b.border_squares);
    bool inside = true;
    for (const double x : {-m, b.square_mm * (b.inner_cols - 1) + m})
      for (const double y : {-m, b.square_mm * (b.inner_rows - 1) + m}) {
        const auto p = sim::project(camera, T * Eigen::Vector3d(x, y, 0));
        inside = inside && p && p->x() > plan.margin_px && p->y() > plan.margin_px &&
                 p->x() < camera.width_px - plan.margin_px && p->y() < camera.height_px - plan.margin_px;
      }
    if (inside) out.push_back(T);
  }
  return out;
}

std::vector<SimulatedCameraView> simulate_camera_views(const sim::CameraModel& camera,
                                                       const CheckerboardTarget& board,
                                                       const BoardViewPlan& plan,
                                                       double noise_sigma, std::uint64_t seed) {
  std::vector<SimulatedCameraView> out;
  std::uint64_t k = 0;
  for (const auto& T : plan_board_views(camera, board, plan, seed)) {
    SimulatedCameraView v;
    v.T_base_board = T;
    v.image = render_checkerboard(camera, board, T, 3, noise_sigma, seed * 1000 + ++k);
    out.push_back(std::move(v));
  }
  return out;
}

}  // namespace pelletcell
