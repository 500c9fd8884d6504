#pragma once
// Camera to laser line scanner (Zhang & Pless, IROS 2004): a checkerboard is shown to both; the
// camera gives the board plane of each view in its frame (normal n, distance d: n . x = d), the
// scanner gives the laser points on the board in its own frame (line profiler: sensor x-z plane).
// With the unknown T_A_sensor = (Phi, Delta) every point P satisfies n . (Phi P + Delta) = d.
// With P_y = 0 this is linear in the 9 numbers (Phi_x, Phi_z, Delta): a linear least-squares
// start, made a rotation, then Gauss-Newton on the point-to-plane distances over 6 DoF.
// Frame A is whatever the planes are given in: the camera (the robot holds the scanner still
// while the board moves: T_camera_sensor) or the flange (planes carried there through known
// flange poses: T_flange_sensor directly).
#include <Eigen/Geometry>
#include <array>
#include <string>
#include <vector>

#include "core/calibration/sphere_hand_eye.h"  // CalibrationRefused
#include "core/geometry/kuka.h"

namespace pelletcell {

struct LaserPlaneView {
  Eigen::Vector3d n_A = Eigen::Vector3d::UnitZ();  // unit normal of the board plane, frame A
  double d_A_mm = 0;                               // the plane: n_A . x = d_A_mm
  std::vector<Eigen::Vector3d> p_sensor_mm;        // laser points on the board (y == 0)
};

struct CameraLaserOptions {
  // Planes with >= min_points each. A line on a plane gives 2 constraints, the linear start has
  // 9 unknowns: 5 views at the least (3 would do for the 6 DoF, but without a start).
  int min_views = 5;
  int min_points = 5;
  double rank_tolerance = 1e-9;       // smallest / largest eigenvalue, column-scaled normal matrix
  double max_rms_mm = 1.0;            // refuse a worse fit (wrong planes or points off the board)
  int max_iterations = 50;
};

struct CameraLaserResult {
  Eigen::Isometry3d T_A_sensor = Eigen::Isometry3d::Identity();
  KukaFrame pose;                               // T_A_sensor in KUKA x y z a b c
  Eigen::Isometry3d linear_T_A_sensor = Eigen::Isometry3d::Identity();  // the linear start
  double rms_mm = 0;                            // point-to-plane RMS
  // sigma^2 (J^T J)^-1 from the point residuals: x y z (mm) of the sensor origin, rotation about
  // the sensor's x y z (deg). Plane errors are shared by all points of a view, so this is a lower
  // bound when the camera's planes are the larger error.
  std::array<double, 6> sigma{};
  double min_scaled_eigenvalue = 0;
  int views = 0, points = 0, iterations = 0;
};

// Throws CalibrationRefused (too few views or points, planes that do not constrain the pose:
// parallel or too few different normals, RMS above the limit) and GeometryError for non-finite
// input or a normal that is not unit length.
CameraLaserResult calibrate_camera_laser(const std::vector<LaserPlaneView>& views,
                                         const CameraLaserOptions& options = {});

// The plane of a board (z = 0 of T_A_board, any side) as LaserPlaneView wants it (d >= 0).
void board_plane(const Eigen::Isometry3d& T_A_board, Eigen::Vector3d& n_A, double& d_A_mm);

// The same plane in frame B, given T_A_B (maps B coordinates to A), with d >= 0: how a plane
// the camera saw is carried into the flange frame (T_camera_flange = T_base_camera^-1 *
// T_base_flange), so that the solver gives T_flange_sensor from views at different robot poses.
void plane_in_frame(const Eigen::Isometry3d& T_A_B, const Eigen::Vector3d& n_A, double d_A_mm,
                    Eigen::Vector3d& n_B, double& d_B_mm);

}  // namespace pelletcell
