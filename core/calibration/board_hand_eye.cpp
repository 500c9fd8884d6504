#include "core/calibration/board_hand_eye.h"

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>

#include <cmath>
#include <string>

#include "core/calibration/number_text.h"
#include "core/common/error.h"

namespace pelletcell {

namespace {

using calibration_text::fmt;

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

Eigen::Matrix3d nearest_rotation(const Eigen::Matrix3d& M) {
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d U = svd.matrixU();
  if ((U * svd.matrixV().transpose()).determinant() < 0) U.col(2) = -U.col(2);
  return U * svd.matrixV().transpose();
}

Eigen::Matrix3d exp_so3(const Eigen::Vector3d& w) {
  const double a = w.norm();
  return a > 0 ? Eigen::AngleAxisd(a, w / a).toRotationMatrix() : Eigen::Matrix3d::Identity();
}

// Rotation diversity of the flange: the relative rotation of every pair in the first pose's
// flange frame of the pair (where AX = XB's relative motions act on X). Their scatter's second
// eigenvalue is the rotation about any axis other than the main one.
void rotation_spread(const std::vector<Eigen::Isometry3d>& A, double& max_deg, double& second_deg,
                     Eigen::Vector3d& main_axis) {
  Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
  int pairs = 0;
  max_deg = 0;
  for (std::size_t i = 0; i < A.size(); ++i)
    for (std::size_t j = i + 1; j < A.size(); ++j) {
      const Eigen::AngleAxisd aa(A[i].linear().transpose() * A[j].linear());
      const Eigen::Vector3d w = rad_to_deg(aa.angle()) * aa.axis();
      S += w * w.transpose();
      max_deg = std::max(max_deg, rad_to_deg(aa.angle()));
      ++pairs;
    }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(S);
  second_deg = std::sqrt(std::max(0.0, eig.eigenvalues()(1)) / std::max(1, pairs));
  main_axis = eig.eigenvectors().col(2);
}

}  // namespace

BoardHandEyeResult calibrate_board_hand_eye(const std::vector<Eigen::Isometry3d>& A,
                                            const std::vector<Eigen::Isometry3d>& B,
                                            const std::vector<Eigen::Vector3d>& q,
                                            const BoardHandEyeOptions& o) {
  if (A.size() != B.size())
    throw GeometryError("board hand-eye: " + std::to_string(A.size()) + " flange poses but " +
                        std::to_string(B.size()) + " board poses");
  for (std::size_t i = 0; i < A.size(); ++i)
    if (!A[i].matrix().allFinite() || !B[i].matrix().allFinite())
      throw GeometryError("board hand-eye: pose " + std::to_string(i) + " is not finite");
  if (q.size() < 3) throw GeometryError("board hand-eye: needs >= 3 board points for the residual");
  for (const auto& p : q)
    if (!p.allFinite()) throw GeometryError("board hand-eye: a board point is not finite");
  const int n = static_cast<int>(A.size());
  if (n < o.min_poses)
    throw CalibrationRefused("board hand-eye needs at least " + std::to_string(o.min_poses) +
                             " poses, got " + std::to_string(n));
  BoardHandEyeResult r;
  r.poses = n;
  Eigen::Vector3d main_axis;
  rotation_spread(A, r.max_rotation_deg, r.second_axis_deg, main_axis);
  if (!(r.max_rotation_deg >= o.min_rotation_deg))
    throw CalibrationRefused("board hand-eye: the flange turns by at most " + fmt("%.2f", r.max_rotation_deg) +
                             " deg between two poses (needs >= " + fmt("%.1f", o.min_rotation_deg) +
                             "): tilt the board 10-30 deg about different axes between the views");
  if (!(r.second_axis_deg >= o.min_second_axis_deg))
    throw CalibrationRefused("board hand-eye: the flange turns about one axis only (flange direction (" +
                             fmt("%.2f", main_axis.x()) + ", " + fmt("%.2f", main_axis.y()) + ", " +
                             fmt("%.2f", main_axis.z()) + "); about any other " + fmt("%.2f", r.second_axis_deg) +
                             " deg RMS, needs >= " + fmt("%.1f", o.min_second_axis_deg) +
                             "): the board's and the camera's shift along it are free; tilt about a second axis");

  // Rotations: (I (x) R_A) vec(R_X) - (R_B^T (x) I) vec(R_Z) = 0, the null vector of the stack.
  Eigen::Matrix<double, 18, 18> KtK = Eigen::Matrix<double, 18, 18>::Zero();
  for (int i = 0; i < n; ++i) {
    Eigen::Matrix<double, 9, 18> K = Eigen::Matrix<double, 9, 18>::Zero();
    const Eigen::Matrix3d RA = A[static_cast<std::size_t>(i)].linear(), RB = B[static_cast<std::size_t>(i)].linear();
    for (int c = 0; c < 3; ++c) K.block<3, 3>(3 * c, 3 * c) = RA;
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) K.block<3, 3>(3 * a, 9 + 3 * b) = -RB(b, a) * Eigen::Matrix3d::Identity();
    KtK += K.transpose() * K;
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 18, 18>> eig(KtK);
  const Eigen::Matrix<double, 18, 1> v = eig.eigenvectors().col(0);
  Eigen::Matrix3d MX = Eigen::Map<const Eigen::Matrix3d>(v.data());
  Eigen::Matrix3d MZ = Eigen::Map<const Eigen::Matrix3d>(v.data() + 9);
  const double det = MX.determinant();
  const double scale = (det < 0 ? -1.0 : 1.0) / std::cbrt(std::abs(det) > 1e-300 ? std::abs(det) : 1e-300);
  Eigen::Matrix3d RX = nearest_rotation(scale * MX), RZ = nearest_rotation(scale * MZ);
  // Translations: R_A t_X - t_Z = R_Z t_B - t_A.
  Eigen::Matrix<double, 6, 6> AtA = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 1> Atb = Eigen::Matrix<double, 6, 1>::Zero();
  for (int i = 0; i < n; ++i) {
    const auto& Ai = A[static_cast<std::size_t>(i)];
    Eigen::Matrix<double, 3, 6> M;
    M << Ai.linear(), -Eigen::Matrix3d::Identity();
    const Eigen::Vector3d b = RZ * B[static_cast<std::size_t>(i)].translation() - Ai.translation();
    AtA += M.transpose() * M;
    Atb += M.transpose() * b;
  }
  const Eigen::Matrix<double, 6, 1> t = AtA.ldlt().solve(Atb);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity(), Z = Eigen::Isometry3d::Identity();
  X.linear() = RX;
  X.translation() = t.head<3>();
  Z.linear() = RZ;
  Z.translation() = t.tail<3>();
  r.closed_form_T_flange_board = X;
  r.closed_form_T_base_camera = Z;

  // Refinement: r_ik = A_i X q_k - Z B_i q_k; X <- X [exp(wx), vx], Z <- Z [exp(wz), vz].
  auto cost = [&](const Eigen::Isometry3d& Xm, const Eigen::Isometry3d& Zm) {
    double c = 0;
    for (int i = 0; i < n; ++i)
      for (const auto& p : q)
        c += (A[static_cast<std::size_t>(i)] * (Xm * p) - Zm * (B[static_cast<std::size_t>(i)] * p)).squaredNorm();
    return c;
  };
  auto update = [](const Eigen::Isometry3d& T, const Eigen::Vector3d& w, const Eigen::Vector3d& dv) {
    Eigen::Isometry3d U = T;
    U.translation() = T.translation() + T.linear() * dv;
    U.linear() = T.linear() * exp_so3(w);
    return U;
  };
  using Mat12 = Eigen::Matrix<double, 12, 12>;
  using Vec12 = Eigen::Matrix<double, 12, 1>;
  double c = cost(X, Z), lambda = 1e-6;
  Mat12 JtJ;
  for (int it = 0; it < o.max_iterations; ++it) {
    JtJ.setZero();
    Vec12 Jtr = Vec12::Zero();
    for (int i = 0; i < n; ++i) {
      const auto& Ai = A[static_cast<std::size_t>(i)];
      const auto& Bi = B[static_cast<std::size_t>(i)];
      const Eigen::Matrix3d RAX = Ai.linear() * X.linear();
      for (const auto& p : q) {
        const Eigen::Vector3d y = Bi * p;
        const Eigen::Vector3d e = Ai * (X * p) - Z * y;
        Eigen::Matrix<double, 3, 12> J;
        J << -RAX * skew(p), RAX, Z.linear() * skew(y), -Z.linear();
        JtJ += J.transpose() * J;
        Jtr += J.transpose() * e;
      }
    }
    r.iterations = it + 1;
    Mat12 H = JtJ;
    H.diagonal() *= 1 + lambda;
    const Vec12 step = -H.ldlt().solve(Jtr);
    const Eigen::Isometry3d Xn = update(X, step.segment<3>(0), step.segment<3>(3));
    const Eigen::Isometry3d Zn = update(Z, step.segment<3>(6), step.segment<3>(9));
    const double cn = cost(Xn, Zn);
    if (cn <= c) {
      X = Xn;
      Z = Zn;
      c = cn;
      lambda = std::max(lambda / 10, 1e-12);
      // Rotations weighed by ~1 m of lever arm: a step that moves nothing by more than ~1 nm.
      if (step.segment<3>(3).norm() + step.segment<3>(9).norm() +
              1000 * (step.segment<3>(0).norm() + step.segment<3>(6).norm()) < 1e-6)
        break;
    } else {
      lambda *= 10;
      if (lambda > 1e8) break;
    }
  }
  const Vec12 s = JtJ.diagonal().cwiseMax(1e-300).cwiseSqrt().cwiseInverse();
  const Mat12 S = s.asDiagonal() * JtJ * s.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Mat12> seig(S);
  r.min_scaled_eigenvalue = seig.eigenvalues()(0) / seig.eigenvalues()(11);
  if (!(r.min_scaled_eigenvalue > o.rank_tolerance))
    throw CalibrationRefused("board hand-eye: the poses do not constrain the board and the camera (scaled "
                             "eigenvalue ratio " + fmt("%.2g", r.min_scaled_eigenvalue) +
                             "): tilt the board about different axes between the views");

  const int points = n * static_cast<int>(q.size());
  r.rms_mm = std::sqrt(c / points);
  double worst = -1;
  for (int i = 0; i < n; ++i) {
    double ci = 0;
    for (const auto& p : q)
      ci += (A[static_cast<std::size_t>(i)] * (X * p) - Z * (B[static_cast<std::size_t>(i)] * p)).squaredNorm();
    r.pose_rms_mm.push_back(std::sqrt(ci / static_cast<double>(q.size())));
    if (r.pose_rms_mm.back() > worst) {
      worst = r.pose_rms_mm.back();
      r.worst_pose = i;
    }
  }
  // A view's error is one rigid motion of the board (the camera's pose estimate, the robot's
  // pose), shared by all its points: 6 independent numbers per view, not 3 per point. Counting
  // per point under-stated the error 1.7x in the bench (5 points per view).
  const double dof = std::max(1, 6 * n - 12);
  const Mat12 cov = (c / dof) * JtJ.inverse();
  auto quad = [&](int k) { return std::sqrt(cov(k, k) + cov(k + 1, k + 1) + cov(k + 2, k + 2)); };
  r.board_sigma_deg = rad_to_deg(quad(0));
  r.board_sigma_mm = quad(3);
  r.camera_sigma_deg = rad_to_deg(quad(6));
  r.camera_sigma_mm = quad(9);
  r.T_flange_board = X;
  r.T_base_camera = Z;
  r.board_pose = to_kuka(X);
  r.camera_pose = to_kuka(Z);
  if (!(r.rms_mm <= o.max_rms_mm))
    throw CalibrationRefused("board hand-eye: board point RMS " + fmt("%.3f", r.rms_mm) + " mm above " +
                             fmt("%.3f", o.max_rms_mm) + " mm (worst pose " + std::to_string(r.worst_pose) +
                             ": a flange pose that does not belong to its view?)");
  return r;
}

}  // namespace pelletcell
