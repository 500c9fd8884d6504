#include "sim_hal/calibration/tcp_session_sim.h"

#include <cmath>
#include <random>

#include "core/common/error.h"

namespace pelletcell {

std::vector<Eigen::Matrix3d> tcp_plan_orientations(const TcpSessionPlan& plan) {
  std::vector<Eigen::Matrix3d> out;
  const Eigen::Matrix3d down = Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const int tilted = plan.poses - 1;
  for (int k = 0; k < plan.poses; ++k) {
    const double roll = deg_to_rad(plan.roll_step_deg * k);
    if (k == 0) {
      out.push_back(down * Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitZ()).toRotationMatrix());
      continue;
    }
    const double az = 2 * kPi * (k - 1) / tilted;
    const Eigen::Vector3d axis(-std::sin(az), std::cos(az), 0);
    out.push_back(Eigen::AngleAxisd(deg_to_rad(plan.tilt_deg), axis).toRotationMatrix() * down *
                  Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitZ()).toRotationMatrix());
  }
  return out;
}

SimulatedTcpSession simulate_tcp_session(const KukaFrame& true_T_flange_tcp, const TcpSessionPlan& plan,
                                         std::uint64_t seed) {
  if (plan.poses < 1 || !(plan.touch_error_mm >= 0) || !(plan.flange_error_mm >= 0) ||
      !(plan.flange_error_deg >= 0))
    throw ConfigError("TCP session plan: needs >= 1 pose and errors >= 0");
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0, 1);
  auto gauss3 = [&](double s) { return Eigen::Vector3d(s * g(rng), s * g(rng), s * g(rng)); };
  SimulatedTcpSession out;
  out.true_T_flange_tcp = true_T_flange_tcp;
  out.pivot_base_mm = plan.pivot_base_mm;
  const Eigen::Isometry3d T_tcp_flange = to_isometry(true_T_flange_tcp).inverse();
  for (const auto& R : tcp_plan_orientations(plan)) {
    Eigen::Isometry3d T_base_tcp = Eigen::Isometry3d::Identity();
    T_base_tcp.linear() = R;
    T_base_tcp.translation() = plan.pivot_base_mm + gauss3(plan.touch_error_mm);
    Eigen::Isometry3d reported = T_base_tcp * T_tcp_flange;
    const Eigen::Vector3d rot = gauss3(deg_to_rad(plan.flange_error_deg));
    Eigen::Isometry3d E = Eigen::Isometry3d::Identity();
    if (rot.norm() > 0) E.linear() = Eigen::AngleAxisd(rot.norm(), rot.normalized()).toRotationMatrix();
    E.translation() = gauss3(plan.flange_error_mm);
    reported = reported * E;  // error about the flange origin, in the flange frame
    out.T_base_tcp.push_back(T_base_tcp);
    out.T_base_flange.push_back(reported);
  }
  return out;
}

KukaFrame offset_tcp(const KukaFrame& nominal, double offset_mm, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0, 1);
  Eigen::Vector3d d(g(rng), g(rng), g(rng));
  while (d.norm() < 1e-6) d = Eigen::Vector3d(g(rng), g(rng), g(rng));
  d = offset_mm * d.normalized();
  KukaFrame f = nominal;
  f.x_mm += d.x();
  f.y_mm += d.y();
  f.z_mm += d.z();
  return f;
}

}  // namespace pelletcell
