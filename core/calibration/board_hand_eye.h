#pragma once
// Board-on-flange hand-eye (robot-world / hand-eye, AX = ZB): the camera is fixed, the robot
// holds the checkerboard at an unknown T_flange_board. Per pose i the robot reports
// A_i = T_base_flange_i and the camera sees B_i = T_camera_board_i, so
//     T_base_flange_i * T_flange_board = T_base_camera * T_camera_board_i.
// Closed form (Kronecker null space for the rotations, then linear least squares for the
// translations), then Gauss-Newton on board points mapped both ways. Pure Eigen: no OpenCV.
#include <Eigen/Geometry>
#include <array>
#include <vector>

#include "core/calibration/sphere_hand_eye.h"  // CalibrationRefused
#include "core/geometry/kuka.h"

namespace pelletcell {

struct BoardHandEyeOptions {
  int min_poses = 5;
  // The flange must turn, and about more than one axis: a rotation about one axis leaves the
  // board's and the camera's shift along it free (each trades against the other).
  double min_rotation_deg = 10;     // largest rotation between two poses
  double min_second_axis_deg = 5;   // RMS rotation between pose pairs about the 2nd principal axis
  double rank_tolerance = 1e-9;     // smallest / largest eigenvalue, column-scaled normal matrix
  double max_rms_mm = 2.0;          // board points, both ways; refuse a worse fit
  int max_iterations = 50;
};

struct BoardHandEyeResult {
  Eigen::Isometry3d T_base_camera = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d T_flange_board = Eigen::Isometry3d::Identity();
  KukaFrame camera_pose, board_pose;  // the two in KUKA x y z a b c
  Eigen::Isometry3d closed_form_T_base_camera = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d closed_form_T_flange_board = Eigen::Isometry3d::Identity();
  // |A_i X q - Z B_i q| over the board points q: RMS over all, per pose, the worst pose.
  double rms_mm = 0;
  std::vector<double> pose_rms_mm;
  int worst_pose = 0;
  // sigma^2 (J^T J)^-1, sigma^2 from the point residuals with 6 degrees of freedom per pose (a
  // pose's error moves all its board points together): translation (mm) and rotation (deg),
  // three axes in quadrature; errors independent between poses assumed.
  double camera_sigma_mm = 0, camera_sigma_deg = 0, board_sigma_mm = 0, board_sigma_deg = 0;
  double max_rotation_deg = 0, second_axis_deg = 0;
  double min_scaled_eigenvalue = 0;
  int poses = 0, iterations = 0;
};

// p_board_mm: the board points the residual is measured on (e.g. the corners of its pattern);
// at least 3 not on one line. Throws CalibrationRefused (too few poses, too little or one-axis
// rotation, a rank-deficient fit, RMS above the limit) and GeometryError for mismatched or
// non-finite input.
BoardHandEyeResult calibrate_board_hand_eye(const std::vector<Eigen::Isometry3d>& T_base_flange,
                                            const std::vector<Eigen::Isometry3d>& T_camera_board,
                                            const std::vector<Eigen::Vector3d>& p_board_mm,
                                            const BoardHandEyeOptions& options = {});

}  // namespace pelletcell
