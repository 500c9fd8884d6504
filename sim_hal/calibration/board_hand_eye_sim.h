#pragma once
// Simulated poses for the board-on-flange hand-eye: the robot holds the checkerboard at a true
// T_flange_board and presents it to the fixed camera at the planned views (camera_session_sim.h:
// inside the picture, tilted about varied axes); the camera reports each board pose with a
// Gaussian error (per axis of the board frame), the robot its flange pose with one (per axis of
// the flange frame). Pose-level: the image pipeline's own error is calibrate-camera's business.
#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "sim_hal/calibration/camera_session_sim.h"

namespace pelletcell {

struct BoardHandEyeErrors {
  double camera_mm = 0, camera_deg = 0;  // the camera's board pose
  double robot_mm = 0, robot_deg = 0;    // the reported flange pose
};

struct SimulatedBoardHandEye {
  std::vector<Eigen::Isometry3d> T_base_flange;   // as reported
  std::vector<Eigen::Isometry3d> T_camera_board;  // as the camera measured
  std::vector<Eigen::Isometry3d> T_base_board;    // true
};

// Deterministic for a seed. ConfigError for negative errors or a plan plan_board_views refuses.
SimulatedBoardHandEye simulate_board_hand_eye(const sim::CameraModel& camera, const CheckerboardTarget& board,
                                              const BoardViewPlan& plan,
                                              const Eigen::Isometry3d& true_T_flange_board,
                                              const BoardHandEyeErrors& errors, std::uint64_t seed);

}  // namespace pelletcell
