#pragma once
// Camera intrinsics and the fixed camera's pose (eye-to-hand) from checkerboard views. The board's
// pose in the base frame is known per view (the robot holds it: T_base_flange * T_flange_board).
// OpenCV (findChessboardCornersSB, calibrateCamera) lives in camera_calibration.cpp only.
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "core/calibration/sphere_hand_eye.h"  // CalibrationRefused
#include "core/geometry/kuka.h"

namespace pelletcell {

struct CheckerboardGeometry {
  int inner_cols = 9;   // inner corners along the board x axis
  int inner_rows = 6;   // along the board y axis
  double square_mm = 25;
};

// Inner corners (px, OpenCV convention: pixel centres at integers), row-major in board order:
// corner (i, j) at board (i * square, j * square, 0), +z of the board towards the camera, the
// square diagonal before corner (0, 0) dark. nullopt if the board is not found. Throws
// GeometryError if the image size does not match the buffer.
std::optional<std::vector<Eigen::Vector2d>> find_checkerboard_corners(
    std::span<const std::uint8_t> grey, int width, int height, const CheckerboardGeometry& board);

struct CameraView {
  std::vector<Eigen::Vector2d> corners_px;
  Eigen::Isometry3d T_base_board = Eigen::Isometry3d::Identity();
};

struct CameraCalibrationOptions {
  int min_views = 5;
  double max_rms_px = 1.0;
};

struct CameraCalibrationResult {
  double fx_px = 0, fy_px = 0, cx_px = 0, cy_px = 0;
  std::array<double, 5> distortion{};          // k1 k2 p1 p2 k3 (k3 held at 0)
  std::array<double, 4> sigma_px{};            // of fx fy cx cy, from OpenCV's covariance
  double rms_px = 0;                           // reprojection RMS over all views
  std::vector<double> view_rms_px;
  Eigen::Isometry3d T_base_camera = Eigen::Isometry3d::Identity();
  KukaFrame camera_pose;                       // T_base_camera in KUKA x y z a b c
  double pose_spread_mm = 0, pose_spread_deg = 0;  // largest per-view deviation from the mean
  std::vector<Eigen::Isometry3d> view_T_base_camera;  // what each view alone gives
  std::vector<Eigen::Isometry3d> view_T_camera_board; // each view's board pose as the camera saw it
  int views = 0;
};

// Throws CalibrationRefused (too few views, reprojection RMS above the limit) and GeometryError
// for corner lists of the wrong size.
CameraCalibrationResult calibrate_camera_checkerboard(const std::vector<CameraView>& views,
                                                      const CheckerboardGeometry& board, int width,
                                                      int height,
                                                      const CameraCalibrationOptions& options = {});

}  // namespace pelletcell
