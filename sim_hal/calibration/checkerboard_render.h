#pragma once
// A checkerboard target seen by the simulated camera: the renderer's pinhole model
// (sim_hal/camera: the cell file's intrinsics and T_base_camera, OpenCV pixel convention, no
// distortion) ray-casts every pixel onto the board plane, supersampled so the edges carry
// sub-pixel information as a real, slightly blurred image would.
#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "sim_hal/camera/camera_renderer.h"

namespace pelletcell {

struct CheckerboardTarget {
  int inner_cols = 9;        // inner corners along the board x axis
  int inner_rows = 6;        // along the board y axis
  double square_mm = 25;
  double border_squares = 1;  // white margin around the pattern (findChessboardCornersSB needs it)
  std::uint8_t dark = 20, light = 220, background = 70;
};

// The camera of config/sim-cell.yaml (1280 x 1024 px, f 1400 px, principal point centred, 900 mm
// above (500, 0) looking straight down): the one the calibration suites and benches simulate.
sim::CameraModel sim_cell_camera();

// Board frame: origin at the first inner corner, x along a row, y along a column, z out of the
// printed face; inner corner (i, j) at (i * square, j * square, 0).
Eigen::Vector3d checkerboard_corner_board(const CheckerboardTarget& board, int col, int row);

// Grey image (row-major, width * height) with the board at T_base_board. supersample >= 1 rays
// per pixel side; noise_sigma grey levels of Gaussian noise (seeded) on top.
std::vector<std::uint8_t> render_checkerboard(const sim::CameraModel& camera,
                                              const CheckerboardTarget& board,
                                              const Eigen::Isometry3d& T_base_board,
                                              int supersample = 4, double noise_sigma = 0,
                                              std::uint64_t seed = 1);

}  // namespace pelletcell
