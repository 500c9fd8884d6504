#pragma once
// A simulated camera calibration session: the robot presents the checkerboard to the fixed
// camera at varied distances and tilts; each view is rendered by the simulated camera
// (checkerboard_render.h) whose intrinsics and pose are the truth the calibration must find.
#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "sim_hal/calibration/checkerboard_render.h"

namespace pelletcell {

struct BoardViewPlan {
  int views = 10;
  double min_distance_mm = 450, max_distance_mm = 650;  // board centre along the optical axis
  double lateral_mm = 50;                               // centre off the axis, up to this
  double min_tilt_deg = 10, max_tilt_deg = 30;          // board normal against the view axis
  double max_turn_deg = 60;                             // about the board normal
  double margin_px = 20;                                // board and border this far inside the image
};

// Board poses (T_base_board) that keep the whole board with its white border inside the picture,
// board +z towards the camera. Deterministic for a seed. ConfigError if the plan cannot be met.
std::vector<Eigen::Isometry3d> plan_board_views(const sim::CameraModel& camera,
                                                const CheckerboardTarget& board,
                                                const BoardViewPlan& plan, std::uint64_t seed);

struct SimulatedCameraView {
  Eigen::Isometry3d T_base_board = Eigen::Isometry3d::Identity();
  std::vector<std::uint8_t> image;  // camera.width_px * camera.height_px grey
};

// Renders each planned view (supersample 3, grey noise of noise_sigma levels).
std::vector<SimulatedCameraView> simulate_camera_views(const sim::CameraModel& camera,
                                                       const CheckerboardTarget& board,
                                                       const BoardViewPlan& plan,
                                                       double noise_sigma, std::uint64_t seed);

}  // namespace pelletcell
