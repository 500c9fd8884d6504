#pragma once
// A simulated camera-to-laser session: the robot carries the scanner (true T_flange_sensor) to
// several poses looking down at a board below the fixed camera; at each the board lies at a
// different tilt across the laser line (camera_laser_sim.h casts the fan), the camera reports
// the board pose with an optional error, the robot its flange pose with an optional error.
// The arm's occlusion of the camera's view is not modelled.
#include <Eigen/Geometry>
#include <cstdint>

#include "core/calibration/camera_laser_session_json.h"
#include "core/geometry/kuka.h"
#include "sim_hal/calibration/camera_laser_sim.h"

namespace pelletcell {

struct CameraLaserSessionPlan {
  int views = 10;
  Eigen::Vector3d board_centre_base_mm{500, 0, 150};  // where the views aim, under the camera
  double lateral_mm = 60;                             // aim point spread (uniform, x and y)
  double max_view_tilt_deg = 30;                      // sensor axis from straight down
  LaserBoardPlan board;        // board against the sensor, range noise, the camera's plane error
  double flange_error_mm = 0;  // robot: reported flange pose off by a Gaussian per axis
  double flange_error_deg = 0;
};

struct SimulatedCameraLaserSession {
  CameraLaserSession session;                    // what the calibration gets (truth recorded)
  std::vector<Eigen::Isometry3d> T_base_flange;  // the true flange poses
};

// Deterministic for a seed. ConfigError for a plan it cannot use.
SimulatedCameraLaserSession simulate_camera_laser_session(const KukaFrame& T_base_camera,
                                                          const KukaFrame& true_T_flange_sensor,
                                                          const CameraLaserSessionPlan& plan,
                                                          std::uint64_t seed);

}  // namespace pelletcell
