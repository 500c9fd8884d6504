#include "core/calibration/camera_laser.h"

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>

#include <cmath>

#include "core/calibration/number_text.h"
#include "core/common/error.h"

namespace pelletcell {

namespace {

using calibration_text::fmt;

// Smallest over largest eigenvalue of the column-scaled normal matrix (scaling makes mm and
// unitless columns comparable).
template <int N>
double scaled_ratio(const Eigen::Matrix<double, N, N>& AtA) {
  const Eigen::Matrix<double, N, 1> s = AtA.diagonal().cwiseMax(1e-300).cwiseSqrt().cwiseInverse();
  const Eigen::Matrix<double, N, N> S = s.asDiagonal() * AtA * s.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, N, N>> eig(S);
  return eig.eigenvalues()(0) / eig.eigenvalues()(N - 1);
}

}  // namespace

void board_plane(const Eigen::Isometry3d& T_A_board, Eigen::Vector3d& n_A, double& d_A_mm) {
  n_A = T_A_board.linear().col(2);
  d_A_mm = n_A.dot(T_A_board.translation());
  if (d_A_mm < 0) {
    n_A = -n_A;
    d_A_mm = -d_A_mm;
  }
}

void plane_in_frame(const Eigen::Isometry3d& T_A_B, const Eigen::Vector3d& n_A, double d_A_mm,
                    Eigen::Vector3d& n_B, double& d_B_mm) {
  // n_A . (R x_B + t) = d_A  <=>  (R^T n_A) . x_B = d_A - n_A . t. Locals first: the outputs
  // may be the inputs.
  const Eigen::Vector3d n = T_A_B.linear().transpose() * n_A;
  const double d = d_A_mm - n_A.dot(T_A_B.translation());
  n_B = d < 0 ? Eigen::Vector3d(-n) : n;
  d_B_mm = std::abs(d);
}

CameraLaserResult calibrate_camera_laser(const std::vector<LaserPlaneView>& all,
                                         const CameraLaserOptions& o) {
  std::vector<const LaserPlaneView*> views;
  int points = 0;
  for (std::size_t j = 0; j < all.size(); ++j) {
    const auto& v = all[j];
    if (!v.n_A.allFinite() || !std::isfinite(v.d_A_mm) || std::abs(v.n_A.norm() - 1) > 1e-6)
      throw GeometryError("camera-laser: view " + std::to_string(j) + ": the plane needs a finite unit normal");
    for (const auto& p : v.p_sensor_mm)
      if (!p.allFinite()) throw GeometryError("camera-laser: view " + std::to_string(j) + ": a point is not finite");
    if (static_cast<int>(v.p_sensor_mm.size()) >= o.min_points) {
      views.push_back(&v);
      points += static_cast<int>(v.p_sensor_mm.size());
    }
  }
  if (static_cast<int>(views.size()) < o.min_views)
    throw CalibrationRefused("camera-laser calibration needs at least " + std::to_string(o.min_views) +
                             " board views with >= " + std::to_string(o.min_points) +
                             " laser points on the board, got " + std::to_string(views.size()));

  // Linear: [Px n^T, Pz n^T, n^T] h = d with h = (Phi_x, Phi_z, Delta).
  Eigen::Matrix<double, 9, 9> AtA = Eigen::Matrix<double, 9, 9>::Zero();
  Eigen::Matrix<double, 9, 1> Atb = Eigen::Matrix<double, 9, 1>::Zero();
  for (const auto* v : views)
    for (const auto& p : v->p_sensor_mm) {
      Eigen::Matrix<double, 9, 1> a;
      a << p.x() * v->n_A, p.z() * v->n_A, v->n_A;
      AtA += a * a.transpose();
      Atb += a * v->d_A_mm;
    }
  const double linear_ratio = scaled_ratio<9>(AtA);
  if (!(linear_ratio > o.rank_tolerance))
    throw CalibrationRefused("camera-laser: the board planes do not constrain the scanner pose (scaled "
                             "eigenvalue ratio " + fmt("%.2g", linear_ratio) +
                             "): show the board at >= 3 clearly different tilts, not parallel to each other");
  // Column-scaled: the Phi columns multiply ~250 mm, Delta multiplies 1.
  const Eigen::Matrix<double, 9, 1> sc = AtA.diagonal().cwiseSqrt().cwiseInverse();
  const Eigen::Matrix<double, 9, 9> As = sc.asDiagonal() * AtA * sc.asDiagonal();
  const Eigen::Matrix<double, 9, 1> h = sc.asDiagonal() * As.ldlt().solve(sc.asDiagonal() * Atb);
  Eigen::Matrix3d M;
  const Eigen::Vector3d x = h.segment<3>(0), z = h.segment<3>(3);
  M << x, z.cross(x), z;
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d R = svd.matrixU() * svd.matrixV().transpose();
  if (R.determinant() < 0) {
    Eigen::Matrix3d U = svd.matrixU();
    U.col(2) = -U.col(2);
    R = U * svd.matrixV().transpose();
  }
  CameraLaserResult r;
  r.views = static_cast<int>(views.size());
  r.points = points;
  r.linear_T_A_sensor.linear() = R;
  r.linear_T_A_sensor.translation() = h.segment<3>(6);

  // Gauss-Newton (Levenberg-Marquardt damped) on r = n . (R P + t) - d; update R <- R exp(w).
  Eigen::Matrix3d Rk = R;
  Eigen::Vector3d tk = h.segment<3>(6);
  auto cost = [&](const Eigen::Matrix3d& Rm, const Eigen::Vector3d& t) {
    double c = 0;
    for (const auto* v : views)
      for (const auto& p : v->p_sensor_mm) {
        const double e = v->n_A.dot(Rm * p + t) - v->d_A_mm;
        c += e * e;
      }
    return c;
  };
  double c = cost(Rk, tk), lambda = 1e-6;
  Eigen::Matrix<double, 6, 6> JtJ;
  for (int it = 0; it < o.max_iterations; ++it) {
    JtJ.setZero();
    Eigen::Matrix<double, 6, 1> Jtr = Eigen::Matrix<double, 6, 1>::Zero();
    for (const auto* v : views) {
      const Eigen::Vector3d a = Rk.transpose() * v->n_A;
      for (const auto& p : v->p_sensor_mm) {
        const double e = v->n_A.dot(Rk * p + tk) - v->d_A_mm;
        Eigen::Matrix<double, 6, 1> J;
        J << p.cross(a), v->n_A;  // d e / d w (R exp(w)), d e / d t
        JtJ += J * J.transpose();
        Jtr += J * e;
      }
    }
    r.iterations = it + 1;
    Eigen::Matrix<double, 6, 6> H = JtJ;
    H.diagonal() *= 1 + lambda;
    const Eigen::Matrix<double, 6, 1> step = -H.ldlt().solve(Jtr);
    const Eigen::Matrix3d Rn = Rk * Eigen::AngleAxisd(step.head<3>().norm(),
                                                      step.head<3>().norm() > 0 ? Eigen::Vector3d(step.head<3>().normalized())
                                                                                : Eigen::Vector3d::UnitX())
                                         .toRotationMatrix();
    const Eigen::Vector3d tn = tk + step.tail<3>();
    const double cn = cost(Rn, tn);
    if (cn <= c) {
      Rk = Rn;
      tk = tn;
      lambda = std::max(lambda / 10, 1e-12);
      const bool done = step.tail<3>().norm() < 1e-9 && step.head<3>().norm() * 300 < 1e-9;
      c = cn;
      if (done) break;
    } else {
      lambda *= 10;
      if (lambda > 1e8) break;
    }
  }
  // Refusal on the final normal matrix as well: the linear system can be regular while the
  // six pose parameters are not (e.g. all planes parallel but the points spread).
  r.min_scaled_eigenvalue = scaled_ratio<6>(JtJ);
  if (!(r.min_scaled_eigenvalue > o.rank_tolerance))
    throw CalibrationRefused("camera-laser: the board planes do not constrain the scanner pose (scaled "
                             "eigenvalue ratio " + fmt("%.2g", r.min_scaled_eigenvalue) +
                             "): tilt the board about different axes between the views");
  r.T_A_sensor.linear() = Rk;
  r.T_A_sensor.translation() = tk;
  r.pose = to_kuka(r.T_A_sensor);
  r.rms_mm = std::sqrt(c / points);
  const double dof = std::max(1, points - 6);
  const Eigen::Matrix<double, 6, 6> cov = (c / dof) * JtJ.inverse();
  // cov is of (w, t); the translation sigma as such, the rotation in deg.
  for (int k = 0; k < 3; ++k) {
    r.sigma[static_cast<std::size_t>(k)] = std::sqrt(cov(k + 3, k + 3));
    r.sigma[static_cast<std::size_t>(k + 3)] = rad_to_deg(std::sqrt(cov(k, k)));
  }
  if (!(r.rms_mm <= o.max_rms_mm))
    throw CalibrationRefused("camera-laser: point-to-plane RMS " + fmt("%.3f", r.rms_mm) + " mm above " +
                             fmt("%.3f", o.max_rms_mm) +
                             " mm (laser points off the board, or planes of other views?)");
  return r;
}

}  // namespace pelletcell
