#include "sim_hal/calibration/checkerboard_render.h"

#include <algorithm>
#include <cmath>
#include <random>

#include "core/common/error.h"
#include "core/geometry/kuka.h"

namespace pelletcell {

sim::CameraModel sim_cell_camera() {
  sim::CameraModel camera;
  camera.width_px = 1280;
  camera.height_px = 1024;
  camera.fx_px = camera.fy_px = 1400;
  camera.cx_px = 640;
  camera.cy_px = 512;
  camera.T_base_camera = to_isometry({500, 0, 900, 0, 0, 180});
  return camera;
}

Eigen::Vector3d checkerboard_corner_board(const CheckerboardTarget& board, int col, int row) {
  return {col * board.square_mm, row * board.square_mm, 0.0};
}

std::vector<std::uint8_t> render_checkerboard(const sim::CameraModel& camera,
                                              const CheckerboardTarget& board,
                                              const Eigen::Isometry3d& T_base_board,
                                              int supersample, double noise_sigma,
                                              std::uint64_t seed) {
  if (camera.width_px <= 0 || camera.height_px <= 0 || supersample < 1 || board.inner_cols < 2 ||
      board.inner_rows < 2 || !(board.square_mm > 0))
    throw ConfigError("checkerboard render: needs an image size, supersample >= 1, >= 2x2 corners");
  // Camera rays in the board frame: the board is the plane z = 0 there.
  const Eigen::Isometry3d T_board_camera = T_base_board.inverse() * camera.T_base_camera;
  const Eigen::Vector3d o = T_board_camera.translation();
  const Eigen::Matrix3d R = T_board_camera.linear();
  const double s = board.square_mm;
  // Squares -1 .. inner (the pattern has inner + 1 squares per side), then the white border.
  const double x_lo = -s * (1 + board.border_squares), x_hi = s * (board.inner_cols + board.border_squares);
  const double y_lo = -s * (1 + board.border_squares), y_hi = s * (board.inner_rows + board.border_squares);
  std::vector<std::uint8_t> image(static_cast<std::size_t>(camera.width_px) * camera.height_px);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  const int n = supersample;
  for (int v = 0; v < camera.height_px; ++v) {
    for (int u = 0; u < camera.width_px; ++u) {
      double sum = 0;
      for (int sv = 0; sv < n; ++sv) {
        for (int su = 0; su < n; ++su) {
          const double uu = u - 0.5 + (su + 0.5) / n, vv = v - 0.5 + (sv + 0.5) / n;
          const Eigen::Vector3d d = R * sim::pixel_ray_camera(camera, uu, vv);
          double grey = board.background;
          if (std::abs(d.z()) > 1e-12) {
            const double t = -o.z() / d.z();
            if (t > 0) {
              const double x = o.x() + t * d.x(), y = o.y() + t * d.y();
              if (x >= x_lo && x <= x_hi && y >= y_lo && y <= y_hi) {
                const double fx = std::floor(x / s), fy = std::floor(y / s);
                const bool in_pattern = x >= -s && x < s * board.inner_cols && y >= -s &&
                                        y < s * board.inner_rows;
                const bool dark_square = (static_cast<long>(fx) + static_cast<long>(fy)) % 2 == 0;
                grey = in_pattern && dark_square ? board.dark : board.light;
              }
            }
          }
          sum += grey;
        }
      }
      double value = sum / (n * n);
      if (noise_sigma > 0) value += noise_sigma * gauss(rng);
      image[static_cast<std::size_t>(v) * camera.width_px + u] =
          static_cast<std::uint8_t>(std::clamp(std::lround(value), 0L, 255L));
    }
  }
  return image;
}

}  // namespace pelletcell
