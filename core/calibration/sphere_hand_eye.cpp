#include "core/calibration/sphere_hand_eye.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <sstream>

namespace pelletcell {

namespace {

constexpr int kParams = 9;  // rotation (3, rad), centroid shift (3, mm), sphere centre (3, mm)
using Vec9 = Eigen::Matrix<double, kParams, 1>;
using Mat9 = Eigen::Matrix<double, kParams, kParams>;
const char* const kParamNames[kParams] = {"rotation about sensor x", "rotation about sensor y",
                                          "rotation about sensor z", "mount x",
                                          "mount y",                 "mount z",
                                          "sphere centre x",         "sphere centre y",
                                          "sphere centre z"};

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

Eigen::Matrix3d exp_so3(const Eigen::Vector3d& w) {
  const double angle = w.norm();
  if (angle < 1e-15) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(angle, w / angle).toRotationMatrix();
}

// The perturbation is a rotation about p_ref (the centroid of the data in the sensor frame) plus a
// shift of p_ref: rotating about the sensor origin instead would couple every rotation with a
// translation through the ~250 mm lever arm to the measured points.
Eigen::Isometry3d perturbation(const Vec9& d, const Eigen::Vector3d& p_ref) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = exp_so3(d.head<3>());
  T.translation() = p_ref + d.segment<3>(3) - T.linear() * p_ref;
  return T;
}

struct Problem {
  const std::vector<const SphereProfile*>& profiles;
  double radius;
  Eigen::Vector3d p_ref;
  int points;
};

void residuals(const Problem& pb, const Eigen::Isometry3d& X, const Eigen::Vector3d& c,
               Eigen::VectorXd& r, Eigen::MatrixXd* J) {
  r.resize(pb.points);
  if (J) J->resize(pb.points, kParams);
  int k = 0;
  for (const SphereProfile* prof : pb.profiles) {
    const Eigen::Isometry3d T = prof->T_base_flange * X;
    const Eigen::Matrix3d R = T.linear();
    for (const Eigen::Vector3d& p : prof->p_sensor_mm) {
      const Eigen::Vector3d q = T * p;
      const Eigen::Vector3d diff = q - c;
      const double dist = diff.norm();
      r(k) = dist - pb.radius;
      if (J) {
        const Eigen::RowVector3d u =
            dist > 1e-12 ? Eigen::RowVector3d(diff.transpose() / dist) : Eigen::RowVector3d::Zero();
        const Eigen::RowVector3d uR = u * R;
        J->block<1, 3>(k, 0) = -uR * skew(p - pb.p_ref);
        J->block<1, 3>(k, 3) = uR;
        J->block<1, 3>(k, 6) = -u;
      }
      ++k;
    }
  }
}

double median_of(std::vector<double> v) {
  if (v.empty()) return 0;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

// 1.4826 * median |r|: the Gaussian sigma of the bulk of the residuals (r is centred on 0 at the
// solution; away from it this over-estimates, which only makes the loss more forgiving).
double robust_sigma(const Eigen::VectorXd& r) {
  std::vector<double> a(static_cast<std::size_t>(r.size()));
  for (Eigen::Index i = 0; i < r.size(); ++i) a[static_cast<std::size_t>(i)] = std::abs(r(i));
  return 1.4826 * median_of(std::move(a));
}

double cauchy_cost(const Eigen::VectorXd& r, double scale) {
  const double s2 = scale * scale;
  return 0.5 * s2 * (r.array().square() / s2).log1p().sum();
}

Eigen::VectorXd cauchy_weights(const Eigen::VectorXd& r, double scale) {
  return (1.0 + (r.array() / scale).square()).inverse().matrix();
}

// Centre of the sphere through points q with free radius, linear: |q|^2 = 2 q.c + (R^2 - |c|^2).
Eigen::Vector3d linear_sphere_center(const std::vector<Eigen::Vector3d>& q) {
  Eigen::MatrixXd A(static_cast<Eigen::Index>(q.size()), 4);
  Eigen::VectorXd b(static_cast<Eigen::Index>(q.size()));
  for (std::size_t i = 0; i < q.size(); ++i) {
    const auto row = static_cast<Eigen::Index>(i);
    A.row(row) << 2 * q[i].x(), 2 * q[i].y(), 2 * q[i].z(), 1.0;
    b(row) = q[i].squaredNorm();
  }
  return A.colPivHouseholderQr().solve(b).head<3>();
}

std::string weakest_direction(const Eigen::VectorXd& v) {
  std::vector<int> idx(kParams);
  for (int i = 0; i < kParams; ++i) idx[static_cast<std::size_t>(i)] = i;
  std::sort(idx.begin(), idx.end(), [&](int a, int b) { return std::abs(v(a)) > std::abs(v(b)); });
  std::ostringstream out;
  out << kParamNames[idx[0]];
  for (int i = 1; i < kParams && std::abs(v(idx[static_cast<std::size_t>(i)])) > 0.2; ++i)
    out << " against " << kParamNames[idx[static_cast<std::size_t>(i)]];
  return out.str();
}

// Smallest eigenvalue of the normal matrix after scaling every column to unit norm, so that
// rad and mm columns compare; and the combination of parameters it leaves free.
std::pair<double, Eigen::VectorXd> scaled_min_eigen(const Mat9& H) {
  const Vec9 d = H.diagonal().cwiseMax(1e-300).cwiseSqrt().cwiseInverse();
  const Mat9 M = d.asDiagonal() * H * d.asDiagonal();
  Eigen::SelfAdjointEigenSolver<Mat9> es(M);
  const double top = es.eigenvalues()(kParams - 1);
  return {top > 0 ? es.eigenvalues()(0) / top : 0.0, es.eigenvectors().col(0)};
}

void refuse_if_unconstrained(const Mat9& H, const SphereCalibrationOptions& o, int profiles) {
  const auto [ratio, vec] = scaled_min_eigen(H);
  if (!(ratio > o.rank_tolerance)) {
    std::ostringstream out;
    out << "the " << profiles << " profiles do not constrain the scanner mount (J^T J is "
        << "rank-deficient, scaled eigenvalue ratio " << ratio << "): " << weakest_direction(vec)
        << " is free. Add poses that tilt the scanner about at least two different axes.";
    throw CalibrationRefused(out.str());
  }
}

double wrap_deg(double d) {
  while (d > 180) d -= 360;
  while (d <= -180) d += 360;
  return d;
}

MountVector mount_vector(const Eigen::Isometry3d& T) {
  const KukaFrame k = to_kuka(T);
  return {k.x_mm, k.y_mm, k.z_mm, k.a_deg, k.b_deg, k.c_deg};
}

void require_finite(const std::vector<SphereProfile>& profiles, double radius) {
  if (!(std::isfinite(radius) && radius > 0))
    throw GeometryError("sphere calibration: the sphere radius must be > 0, got " +
                        std::to_string(radius));
  for (std::size_t i = 0; i < profiles.size(); ++i) {
    if (!profiles[i].T_base_flange.matrix().allFinite())
      throw GeometryError("sphere calibration: flange pose of profile " + std::to_string(i) +
                          " is not finite");
    for (const auto& p : profiles[i].p_sensor_mm)
      if (!p.allFinite())
        throw GeometryError("sphere calibration: profile " + std::to_string(i) +
                            " has a non-finite point");
  }
}

}  // namespace

SphereCalibrationResult calibrate_scanner_sphere(const std::vector<SphereProfile>& profiles,
                                                 const SphereCalibrationOptions& o) {
  require_finite(profiles, o.sphere_radius_mm);
  std::vector<const SphereProfile*> used;
  int points = 0;
  Eigen::Vector3d p_sum = Eigen::Vector3d::Zero();
  for (const SphereProfile& p : profiles) {
    if (static_cast<int>(p.p_sensor_mm.size()) < o.min_points_per_profile) continue;
    used.push_back(&p);
    points += static_cast<int>(p.p_sensor_mm.size());
    for (const auto& q : p.p_sensor_mm) p_sum += q;
  }
  if (static_cast<int>(used.size()) < o.min_profiles)
    throw CalibrationRefused("sphere calibration needs at least " + std::to_string(o.min_profiles) +
                             " profiles with >= " + std::to_string(o.min_points_per_profile) +
                             " points on the sphere, got " + std::to_string(used.size()) + " of " +
                             std::to_string(profiles.size()));
  const Problem pb{used, o.sphere_radius_mm, p_sum / points, points};

  Eigen::Isometry3d X = to_isometry(o.initial_T_flange_sensor);
  std::vector<Eigen::Vector3d> q0;
  q0.reserve(static_cast<std::size_t>(points));
  for (const SphereProfile* prof : used)
    for (const auto& p : prof->p_sensor_mm) q0.push_back(prof->T_base_flange * X * p);
  Eigen::Vector3d c = linear_sphere_center(q0);
  if (!c.allFinite()) c = Eigen::Vector3d::Zero();

  Eigen::VectorXd r;
  Eigen::MatrixXd J;
  residuals(pb, X, c, r, &J);
  refuse_if_unconstrained(J.transpose() * J, o, static_cast<int>(used.size()));

  double lambda = 1e-3;
  bool converged = false;
  int it = 0;
  for (; it < o.max_iterations && !converged; ++it) {
    const double scale = std::max(o.min_scale_mm, o.cauchy_factor * robust_sigma(r));
    const Eigen::VectorXd w = cauchy_weights(r, scale);
    const Mat9 H = J.transpose() * w.asDiagonal() * J;
    const Vec9 g = J.transpose() * w.asDiagonal() * r;
    const double cost = cauchy_cost(r, scale);
    bool stepped = false;
    for (int tries = 0; tries < 12 && !stepped; ++tries) {
      Mat9 A = H;
      A.diagonal() += lambda * H.diagonal().cwiseMax(1e-12);
      const Vec9 step = -A.ldlt().solve(g);
      const Eigen::Isometry3d X_try = X * perturbation(step, pb.p_ref);
      const Eigen::Vector3d c_try = c + step.tail<3>();
      Eigen::VectorXd r_try;
      residuals(pb, X_try, c_try, r_try, nullptr);
      const double cost_try = cauchy_cost(r_try, scale);
      if (cost_try <= cost) {
        X = X_try;
        c = c_try;
        lambda = std::max(lambda / 10, 1e-9);
        stepped = true;
        // Converged when the step moves no measured point by more than ~1 nm.
        converged = step.head<3>().norm() * 300 + step.segment<3>(3).norm() +
                        step.tail<3>().norm() < 1e-6 ||
                    cost - cost_try <= 1e-14 * std::max(cost, 1e-300);
      } else {
        lambda *= 10;
      }
    }
    residuals(pb, X, c, r, &J);
    if (!stepped) converged = true;  // no decrease possible at any damping: a minimum
  }
  if (!converged)
    throw CalibrationRefused("sphere calibration did not converge in " +
                             std::to_string(o.max_iterations) + " iterations");

  SphereCalibrationResult res;
  res.T_flange_sensor = X;
  res.mount = to_kuka(X);
  res.center_base_mm = c;
  res.iterations = it;
  res.profiles_used = static_cast<int>(used.size());
  res.points_used = points;
  res.p_ref_sensor_mm = pb.p_ref;
  res.robust_sigma_mm = robust_sigma(r);
  const double scale = std::max(o.min_scale_mm, o.cauchy_factor * res.robust_sigma_mm);
  const Eigen::VectorXd w = cauchy_weights(r, scale);
  double sum2 = 0;
  for (Eigen::Index i = 0; i < r.size(); ++i) {
    if (std::abs(r(i)) >= 3 * std::max(res.robust_sigma_mm, 1e-9)) continue;
    sum2 += r(i) * r(i);
    ++res.inliers;
  }
  res.rms_mm = res.inliers > 0 ? std::sqrt(sum2 / res.inliers) : 0;

  const Mat9 H = J.transpose() * w.asDiagonal() * J;
  refuse_if_unconstrained(H, o, res.profiles_used);
  res.min_scaled_eigenvalue = scaled_min_eigen(H).first;
  const double dof = std::max(1.0, w.sum() - kParams);
  const double sigma2 = (w.array() * r.array().square()).sum() / dof;
  const Mat9 cov = sigma2 * H.ldlt().solve(Mat9::Identity());
  for (int i = 0; i < 3; ++i) {
    res.rotation_sigma_deg[static_cast<std::size_t>(i)] = rad_to_deg(std::sqrt(cov(i, i)));
    res.centroid_sigma_mm[static_cast<std::size_t>(i)] = std::sqrt(cov(3 + i, 3 + i));
    res.center_sigma_mm[static_cast<std::size_t>(i)] = std::sqrt(cov(6 + i, 6 + i));
  }
  for (int i = 0; i < 6; ++i)
    for (int j = i + 1; j < 6; ++j) {
      const double corr = std::abs(cov(i, j)) / std::sqrt(cov(i, i) * cov(j, j));
      if (corr > res.max_mount_correlation) {
        res.max_mount_correlation = corr;
        res.max_correlation_pair = {i, j};
      }
    }
  // KUKA parameters: propagate through the numerical Jacobian of to_kuka(X * perturbation).
  Eigen::Matrix<double, 6, 6> Jk;
  for (int k = 0; k < 6; ++k) {
    const double h = k < 3 ? 1e-6 : 1e-4;
    Vec9 d = Vec9::Zero();
    d(k) = h;
    const MountVector mp = mount_vector(X * perturbation(d, pb.p_ref));
    d(k) = -h;
    const MountVector mm = mount_vector(X * perturbation(d, pb.p_ref));
    for (int i = 0; i < 6; ++i) {
      const double diff = i < 3 ? mp[static_cast<std::size_t>(i)] - mm[static_cast<std::size_t>(i)]
                                : wrap_deg(mp[static_cast<std::size_t>(i)] -
                                           mm[static_cast<std::size_t>(i)]);
      Jk(i, k) = diff / (2 * h);
    }
  }
  const Eigen::Matrix<double, 6, 6> cov_k = Jk * cov.topLeftCorner<6, 6>() * Jk.transpose();
  for (int i = 0; i < 6; ++i) res.mount_sigma[static_cast<std::size_t>(i)] = std::sqrt(cov_k(i, i));

  if (res.max_mount_correlation > o.max_correlation) {
    std::ostringstream out;
    out << "the poses do not separate the scanner mount parameters: " << kParamNames[res.max_correlation_pair[0]]
        << " and " << kParamNames[res.max_correlation_pair[1]] << " correlate "
        << res.max_mount_correlation << " (limit " << o.max_correlation
        << "). Vary the tilt of the scanner more (about two axes) and the side it sees the sphere from.";
    throw CalibrationRefused(out.str());
  }
  if (res.inliers * 2 < points)
    throw CalibrationRefused("sphere calibration: only " + std::to_string(res.inliers) + " of " +
                             std::to_string(points) + " points fit one sphere");
  if (res.rms_mm > o.max_rms_mm)
    throw CalibrationRefused("sphere calibration: the points do not lie on one sphere of radius " +
                             std::to_string(o.sphere_radius_mm) + " mm (RMS " +
                             std::to_string(res.rms_mm) + " mm > " + std::to_string(o.max_rms_mm) +
                             "): wrong radius, points off the sphere, or a mount far from nominal");
  return res;
}

SpherePredictionCheck check_sphere_prediction(const SphereCalibrationResult& fit,
                                              const std::vector<SphereProfile>& profiles,
                                              double sphere_radius_mm) {
  require_finite(profiles, sphere_radius_mm);
  SpherePredictionCheck out;
  std::vector<const SphereProfile*> used;
  int points = 0;
  for (const SphereProfile& p : profiles) {
    if (p.p_sensor_mm.empty()) continue;
    used.push_back(&p);
    points += static_cast<int>(p.p_sensor_mm.size());
  }
  out.profiles = static_cast<int>(used.size());
  if (points == 0) return out;
  const Problem pb{used, sphere_radius_mm, fit.p_ref_sensor_mm, points};
  Eigen::VectorXd r;
  Eigen::MatrixXd J;
  residuals(pb, fit.T_flange_sensor, fit.center_base_mm, r, nullptr);
  // Outliers are judged against the held-out residuals' own spread around their median, so a
  // systematic offset (a wrong mount) stays in the RMS instead of being rejected.
  std::vector<double> rv(r.data(), r.data() + r.size());
  const double med = median_of(rv);
  std::vector<double> dev(rv.size());
  for (std::size_t i = 0; i < rv.size(); ++i) dev[i] = std::abs(rv[i] - med);
  const double sig = std::max(1.4826 * median_of(dev), 1e-6);
  double sum2 = 0;
  for (const double v : rv) {
    if (std::abs(v - med) > 5 * sig) continue;
    sum2 += v * v;
    out.max_abs_mm = std::max(out.max_abs_mm, std::abs(v));
    ++out.points;
  }
  out.rms_mm = out.points > 0 ? std::sqrt(sum2 / out.points) : 0;

  // Centre from the held-out profiles alone, mount fixed: Gauss-Newton on c with Cauchy weights.
  Eigen::Vector3d c = fit.center_base_mm;
  for (int it = 0; it < 30; ++it) {
    residuals(pb, fit.T_flange_sensor, c, r, &J);
    const double scale = std::max(1e-3, 3 * robust_sigma(r));
    const Eigen::VectorXd w = cauchy_weights(r, scale);
    const Eigen::MatrixXd Jc = J.rightCols<3>();
    const Eigen::Matrix3d H = Jc.transpose() * w.asDiagonal() * Jc;
    const Eigen::Vector3d step = -H.ldlt().solve(Jc.transpose() * w.asDiagonal() * r);
    if (!step.allFinite()) break;
    c += step;
    if (step.norm() < 1e-9) break;
  }
  out.center_shift_mm = (c - fit.center_base_mm).norm();
  return out;
}

std::string describe(const SphereCalibrationResult& r) {
  std::ostringstream out;
  out.setf(std::ios::fixed);
  out.precision(4);
  const KukaFrame& m = r.mount;
  out << "T_flange_sensor: x " << m.x_mm << " y " << m.y_mm << " z " << m.z_mm << " mm, a "
      << m.a_deg << " b " << m.b_deg << " c " << m.c_deg << " deg\n";
  out << "sigma: x " << r.mount_sigma[0] << " y " << r.mount_sigma[1] << " z " << r.mount_sigma[2]
      << " mm, a " << r.mount_sigma[3] << " b " << r.mount_sigma[4] << " c " << r.mount_sigma[5]
      << " deg\n";
  out << "sigma at the data centroid (" << r.p_ref_sensor_mm.x() << ", " << r.p_ref_sensor_mm.y()
      << ", " << r.p_ref_sensor_mm.z() << ") mm: position " << r.centroid_sigma_mm[0] << " "
      << r.centroid_sigma_mm[1] << " " << r.centroid_sigma_mm[2] << " mm, rotation "
      << r.rotation_sigma_deg[0] << " " << r.rotation_sigma_deg[1] << " " << r.rotation_sigma_deg[2]
      << " deg\n";
  out << "sphere centre: " << r.center_base_mm.x() << " " << r.center_base_mm.y() << " "
      << r.center_base_mm.z() << " mm (sigma " << r.center_sigma_mm[0] << " "
      << r.center_sigma_mm[1] << " " << r.center_sigma_mm[2] << ")\n";
  out << "residual RMS " << r.rms_mm << " mm (robust sigma " << r.robust_sigma_mm << "), "
      << r.inliers << " of " << r.points_used << " points in " << r.profiles_used
      << " profiles, " << r.iterations << " iterations, max mount correlation "
      << r.max_mount_correlation << "\n";
  return out.str();
}

}  // namespace pelletcell
