#include "core/calibration/tcp_pivot.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/calibration/number_text.h"
#include "core/common/error.h"
#include "core/geometry/kuka.h"

namespace pelletcell {

namespace {

using calibration_text::fmt;

// A direction, its largest component made positive and rounded to 0.01 without "-0.00".
std::string direction(Eigen::Vector3d v) {
  Eigen::Index k = 0;
  v.cwiseAbs().maxCoeff(&k);
  if (v(k) < 0) v = -v;
  for (int i = 0; i < 3; ++i) v(i) = std::round(v(i) * 100) / 100 + 0.0;
  char buf[96];
  std::snprintf(buf, sizeof buf, "(%.2f, %.2f, %.2f)", v.x(), v.y(), v.z());
  return buf;
}

}  // namespace

TcpPivotResult calibrate_tcp_pivot(const std::vector<Eigen::Isometry3d>& poses,
                                   const TcpPivotOptions& options) {
  const int n = static_cast<int>(poses.size());
  for (int i = 0; i < n; ++i)
    if (!poses[static_cast<std::size_t>(i)].matrix().allFinite())
      throw GeometryError("TCP calibration: pose " + std::to_string(i) + " is not finite");
  if (n < std::max(options.min_poses, 3))
    throw CalibrationRefused("TCP calibration needs at least " + std::to_string(std::max(options.min_poses, 3)) +
                             " poses touching the point, got " + std::to_string(n));
  // Normal equations of the stacked [R_i -I] x = -t_i, built directly (6 x 6).
  Eigen::Matrix<double, 6, 6> AtA = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 1> Atb = Eigen::Matrix<double, 6, 1>::Zero();
  for (const auto& T : poses) {
    Eigen::Matrix<double, 3, 6> A;
    A << T.linear(), -Eigen::Matrix3d::Identity();
    AtA += A.transpose() * A;
    Atb += A.transpose() * (-T.translation());
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> eig(AtA);
  const auto& lambda = eig.eigenvalues();  // ascending
  TcpPivotResult r;
  r.poses = n;
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j)
      r.max_angle_deg = std::max(r.max_angle_deg, rotation_distance_deg(poses[static_cast<std::size_t>(i)],
                                                                        poses[static_cast<std::size_t>(j)]));
  // Below 1e-14 of the largest eigenvalue the smallest is rounding noise: rank-deficient.
  r.condition = lambda(0) > lambda(5) * 1e-14 ? std::sqrt(lambda(5) / lambda(0)) : INFINITY;
  if (!(r.condition <= options.max_condition)) {
    // The weakest direction: how the TCP and the point move together unseen.
    const Eigen::Matrix<double, 6, 1> w = eig.eigenvectors().col(0);
    const Eigen::Vector3d d_tcp = w.head<3>().norm() > 1e-9 ? Eigen::Vector3d(w.head<3>().normalized())
                                                           : Eigen::Vector3d::UnitZ();
    // Turning about that direction does not help; what the poses lack is tilting it.
    double d_spread = 0;
    for (const auto& a : poses)
      for (const auto& b : poses)
        d_spread = std::max(d_spread, rad_to_deg(std::acos(std::clamp(
                                          (a.linear() * d_tcp).dot(b.linear() * d_tcp), -1.0, 1.0))));
    throw CalibrationRefused(
        "TCP calibration: the " + std::to_string(n) + " flange orientations are too alike (condition " +
        (std::isfinite(r.condition) ? fmt("%.1f", r.condition) : std::string("infinite")) + " > " +
        fmt("%.1f", options.max_condition) + "): the TCP along flange direction " + direction(d_tcp) +
        " is barely constrained, that direction turns by at most " + fmt("%.1f", d_spread) +
        " deg between the poses; touch the point with the tool tilted 20-45 deg about at least two "
        "different axes");
  }
  const Eigen::Matrix<double, 6, 6> inv =
      eig.eigenvectors() * lambda.cwiseInverse().asDiagonal() * eig.eigenvectors().transpose();
  const Eigen::Matrix<double, 6, 1> x = inv * Atb;
  r.p_flange_tcp_mm = x.head<3>();
  r.p_base_pivot_mm = x.tail<3>();
  double sum2 = 0;
  for (int i = 0; i < n; ++i) {
    const auto& T = poses[static_cast<std::size_t>(i)];
    const double e = (T * r.p_flange_tcp_mm - r.p_base_pivot_mm).norm();
    r.residual_mm.push_back(e);
    sum2 += e * e;
    if (e > r.max_residual_mm) {
      r.max_residual_mm = e;
      r.worst_pose = i;
    }
  }
  r.rms_mm = std::sqrt(sum2 / n);
  r.sigma_mm = std::sqrt(sum2 / (3.0 * n - 6.0));
  r.covariance = r.sigma_mm * r.sigma_mm * inv;
  for (int k = 0; k < 3; ++k) {
    r.tcp_sigma_mm[static_cast<std::size_t>(k)] = std::sqrt(r.covariance(k, k));
    r.pivot_sigma_mm[static_cast<std::size_t>(k)] = std::sqrt(r.covariance(k + 3, k + 3));
  }
  if (!(r.rms_mm <= options.max_rms_mm))
    throw CalibrationRefused("TCP calibration: residual RMS " + fmt("%.3f", r.rms_mm) + " mm above " +
                             fmt("%.3f", options.max_rms_mm) + " mm; worst pose " +
                             std::to_string(r.worst_pose) + " misses the point by " +
                             fmt("%.3f", r.max_residual_mm) +
                             " mm (did it touch the same point? re-teach it or leave it out)");
  return r;
}

TcpPivotPrediction check_tcp_prediction(const Eigen::Vector3d& p_flange_tcp_mm,
                                        const Eigen::Vector3d& p_base_pivot_mm,
                                        const std::vector<Eigen::Isometry3d>& poses) {
  TcpPivotPrediction p;
  double sum2 = 0;
  for (const auto& T : poses) {
    const double e = (T * p_flange_tcp_mm - p_base_pivot_mm).norm();
    sum2 += e * e;
    p.max_mm = std::max(p.max_mm, e);
    ++p.poses;
  }
  if (p.poses > 0) p.rms_mm = std::sqrt(sum2 / p.poses);
  return p;
}

std::string describe(const TcpPivotResult& r) {
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "TCP (flange) %.4f %.4f %.4f mm, sigma %.4f %.4f %.4f mm; point (base) %.3f %.3f %.3f mm\n"
                "%d poses, largest rotation between two %.1f deg, condition %.2f, residual RMS %.4f mm "
                "(max %.4f at pose %d)\n",
                r.p_flange_tcp_mm.x(), r.p_flange_tcp_mm.y(), r.p_flange_tcp_mm.z(), r.tcp_sigma_mm[0],
                r.tcp_sigma_mm[1], r.tcp_sigma_mm[2], r.p_base_pivot_mm.x(), r.p_base_pivot_mm.y(),
                r.p_base_pivot_mm.z(), r.poses, r.max_angle_deg, r.condition, r.rms_mm,
                r.max_residual_mm, r.worst_pose);
  return buf;
}

}  // namespace pelletcell
