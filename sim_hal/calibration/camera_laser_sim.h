#pragma once
// Simulated camera-to-laser views: a flat board at random poses in front of a line scanner with
// a known true T_A_sensor (A: the camera frame); the laser fan (sensor x-z plane) cast onto the
// board gives the points the scanner would report (measuring range, range noise); the board plane
// is what the camera's pose estimate of the board gives, with an optional error per view (tilt of
// the normal, shift along it).
#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "core/calibration/camera_laser.h"

namespace pelletcell {

struct LaserBoardPlan {
  int views = 8;
  double min_range_mm = 200, max_range_mm = 280;  // board centre along the sensor z axis
  double max_tilt_deg = 35;                       // board normal against the sensor's view axis
  double half_x_mm = 125, half_y_mm = 87.5;       // board extent about its centre (9 x 6 board + border)
  int rays = 200;
  double fan_half_angle_deg = 11.3;
  double z_min_mm = 190, z_max_mm = 290;          // measuring range along sensor z
  double noise_mm = 0.012;                        // along the ray
  double plane_error_deg = 0, plane_error_mm = 0; // Gaussian, per view
};

struct SimulatedLaserBoardView {
  Eigen::Isometry3d T_A_board = Eigen::Isometry3d::Identity();  // true board pose
  // The board pose as the camera measured it (its plane is view's); equal to T_A_board without
  // a plane error.
  Eigen::Isometry3d T_A_board_measured = Eigen::Isometry3d::Identity();
  LaserPlaneView view;                                          // plane as measured + points
};

// Deterministic for a seed. ConfigError for a plan it cannot use.
std::vector<SimulatedLaserBoardView> simulate_laser_board_views(const Eigen::Isometry3d& T_A_sensor,
                                                                const LaserBoardPlan& plan,
                                                                std::uint64_t seed);

}  // namespace pelletcell
