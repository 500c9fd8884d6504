#pragma once
// Tool centre point from a pivot (the KUKA "XYZ 4-point" method, N points): the TCP touches one
// fixed point from N >= 4 flange orientations, so for every pose i
//     R_i * p_flange_tcp + t_i = p_base_pivot
// with T_base_flange_i = (R_i, t_i) as the robot reports it. Stacked, [R_i  -I] [p_tcp; p_pivot]
// = -t_i is linear in the six unknowns; we solve it by least squares. Only the TCP's position
// comes out: the orientation of the tool frame (a b c of T_flange_tcp) is not seen by a pivot.
#include <Eigen/Geometry>
#include <array>
#include <string>
#include <vector>

#include "core/calibration/sphere_hand_eye.h"  // CalibrationRefused

namespace pelletcell {

struct TcpPivotOptions {
  int min_poses = 4;
  // Refuse when the orientations are too alike: the condition number of the stacked system
  // (sqrt of the largest over the smallest eigenvalue of A^T A). For poses tilted by t (rad) on
  // a cone about the vertical it is ~ 2.1 / t, so 15 asks for a tilt of ~ 8 deg; the TCP error
  // grows as 1 / t (bench/calibration: 5 deg gives 4x the error of 30 deg).
  double max_condition = 15;
  // Refuse a fit whose residual RMS is worse (a pose that did not touch the point, the wrong
  // point, a robot far off its reported pose).
  double max_rms_mm = 0.5;
};

struct TcpPivotResult {
  Eigen::Vector3d p_flange_tcp_mm = Eigen::Vector3d::Zero();  // TCP in the flange frame
  Eigen::Vector3d p_base_pivot_mm = Eigen::Vector3d::Zero();  // the touched point, base frame
  // sigma^2 (A^T A)^-1, sigma^2 = sum |r_i|^2 / (3N - 6): from the scatter of the residuals, so
  // pose noise of the robot and of the touch both enter (as independent per pose).
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Zero();
  std::array<double, 3> tcp_sigma_mm{};
  std::array<double, 3> pivot_sigma_mm{};
  double sigma_mm = 0;                   // per coordinate, from the residuals
  std::vector<double> residual_mm;       // per pose: |R_i p_tcp + t_i - p_pivot|
  double rms_mm = 0;                     // sqrt(mean |r_i|^2)
  double max_residual_mm = 0;
  int worst_pose = -1;
  double condition = 0;
  double max_angle_deg = 0;              // largest rotation between two poses (turns about the
                                         // tool axis count: this alone says little)
  int poses = 0;
};

// Throws CalibrationRefused (fewer than min_poses, orientations too alike, residuals above
// max_rms_mm; the message says what to change) and GeometryError for non-finite poses.
TcpPivotResult calibrate_tcp_pivot(const std::vector<Eigen::Isometry3d>& T_base_flange,
                                   const TcpPivotOptions& options = {});

// Poses the fit did not use: how far the fitted TCP lands from the fitted point on each.
struct TcpPivotPrediction {
  int poses = 0;
  double rms_mm = 0;
  double max_mm = 0;
};
TcpPivotPrediction check_tcp_prediction(const Eigen::Vector3d& p_flange_tcp_mm,
                                        const Eigen::Vector3d& p_base_pivot_mm,
                                        const std::vector<Eigen::Isometry3d>& T_base_flange);

std::string describe(const TcpPivotResult& r);

}  // namespace pelletcell
