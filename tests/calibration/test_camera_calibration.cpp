// Camera intrinsics and T_base_camera from checkerboards rendered by the simulated camera's
// pinhole model, against the renderer's true intrinsics (config/sim-cell.yaml's camera: fx = fy =
// 1400, cx 640, cy 512, no distortion) and pose (500, 0, 900, 0, 0, 180).
#include <catch2/catch.hpp>

#include <random>

#include "core/calibration/camera_calibration.h"
#include "core/common/error.h"
#include "sim_hal/calibration/checkerboard_render.h"

using namespace pelletcell;

namespace {

// Board poses the robot would present: centre 450..650 mm below the camera, tilted 10..30 deg
// about varied axes, turned about its normal, the board's +z up (to the camera); only poses that
// keep the whole board and its white border 20 px inside the picture.
std::vector<Eigen::Isometry3d> board_poses(const CheckerboardTarget& b, int n, std::uint64_t seed) {
  const auto cam = sim_cell_camera();
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<Eigen::Isometry3d> out;
  const Eigen::Vector3d half(b.square_mm * (b.inner_cols - 1) / 2, b.square_mm * (b.inner_rows - 1) / 2, 0);
  while (static_cast<int>(out.size()) < n) {
    const double tilt = deg_to_rad(10 + 20 * std::abs(u(rng)));
    const double az = kPi * u(rng), turn = deg_to_rad(60 * u(rng));
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = (Eigen::AngleAxisd(tilt, Eigen::Vector3d(std::cos(az), std::sin(az), 0)) *
                  Eigen::AngleAxisd(turn, Eigen::Vector3d::UnitZ()))
                     .toRotationMatrix();
    const Eigen::Vector3d centre(500 + 50 * u(rng), 40 * u(rng), 350 + 100 * u(rng));
    T.translation() = centre - T.linear() * half;
    const double m = b.square_mm * (1 + b.border_squares);
    bool inside = true;
    for (const double x : {-m, b.square_mm * (b.inner_cols - 1) + m})
      for (const double y : {-m, b.square_mm * (b.inner_rows - 1) + m}) {
        const auto p = sim::project(cam, T * Eigen::Vector3d(x, y, 0));
        inside = inside && p && p->x() > 20 && p->y() > 20 && p->x() < cam.width_px - 20 &&
                 p->y() < cam.height_px - 20;
      }
    if (inside) out.push_back(T);
  }
  return out;
}

CheckerboardGeometry geometry(const CheckerboardTarget& b) {
  return {b.inner_cols, b.inner_rows, b.square_mm};
}

}  // namespace

TEST_CASE("checkerboard corners are found where the camera model projects them", "[calibration][camera]") {
  const auto cam = sim_cell_camera();
  const CheckerboardTarget board;
  for (const auto& T : board_poses(board, 3, 2)) {
    const auto img = render_checkerboard(cam, board, T);
    const auto corners = find_checkerboard_corners(img, cam.width_px, cam.height_px, geometry(board));
    REQUIRE(corners.has_value());
    double max_err = 0, sum2 = 0;
    for (int j = 0; j < board.inner_rows; ++j)
      for (int i = 0; i < board.inner_cols; ++i) {
        const auto truth = sim::project(cam, T * checkerboard_corner_board(board, i, j));
        REQUIRE(truth.has_value());
        const double e = ((*corners)[static_cast<std::size_t>(j * board.inner_cols + i)] - *truth).norm();
        max_err = std::max(max_err, e);
        sum2 += e * e;
      }
    // Sub-pixel and in board order (a wrong order is off by a square, > 30 px).
    const double rms = std::sqrt(sum2 / (board.inner_cols * board.inner_rows));
    INFO("corner error rms " << rms << " max " << max_err << " px");
    CHECK(rms < 0.15);
    CHECK(max_err < 0.5);
  }
  // No board: nothing found; a buffer of the wrong size is an error.
  CheckerboardTarget none = board;
  const auto far = to_isometry({5000, 0, 0, 0, 0, 0});
  CHECK_FALSE(find_checkerboard_corners(render_checkerboard(cam, none, far), cam.width_px, cam.height_px,
                                        geometry(board)).has_value());
  std::vector<std::uint8_t> small(100);
  CHECK_THROWS_AS(find_checkerboard_corners(small, 10, 11, geometry(board)), GeometryError);
}

TEST_CASE("camera calibration recovers the renderer's intrinsics and pose", "[calibration][camera]") {
  const auto cam = sim_cell_camera();
  const CheckerboardTarget board;
  std::vector<CameraView> views;
  int k = 0;
  for (const auto& T : board_poses(board, 10, 7)) {
    const auto img = render_checkerboard(cam, board, T, 3, 2.0, static_cast<std::uint64_t>(++k));
    const auto corners = find_checkerboard_corners(img, cam.width_px, cam.height_px, geometry(board));
    REQUIRE(corners.has_value());
    views.push_back({*corners, T});
  }
  const auto r = calibrate_camera_checkerboard(views, geometry(board), cam.width_px, cam.height_px);
  INFO("fx " << r.fx_px << " fy " << r.fy_px << " cx " << r.cx_px << " cy " << r.cy_px << " sigma "
       << r.sigma_px[0] << " " << r.sigma_px[1] << " " << r.sigma_px[2] << " " << r.sigma_px[3]
       << " rms " << r.rms_px << " k1 " << r.distortion[0] << " pose spread " << r.pose_spread_mm
       << " mm " << r.pose_spread_deg << " deg");
  CHECK(r.rms_px < 0.2);
  CHECK(std::abs(r.fx_px - cam.fx_px) < std::max(4 * r.sigma_px[0], 0.5));
  CHECK(std::abs(r.fy_px - cam.fy_px) < std::max(4 * r.sigma_px[1], 0.5));
  CHECK(std::abs(r.cx_px - cam.cx_px) < std::max(4 * r.sigma_px[2], 0.5));
  CHECK(std::abs(r.cy_px - cam.cy_px) < std::max(4 * r.sigma_px[3], 0.5));
  CHECK(std::abs(r.distortion[0]) < 0.01);
  const double e_mm = translation_distance_mm(r.T_base_camera, cam.T_base_camera);
  const double e_deg = rotation_distance_deg(r.T_base_camera, cam.T_base_camera);
  INFO("pose error " << e_mm << " mm " << e_deg << " deg");
  // The pose inherits the intrinsics' uncertainty: a focal length off by sigma_f moves the
  // camera along its axis by d * sigma_f / f (d ~ 550 mm to the boards), a principal point off
  // by sigma_c turns it by sigma_c / f rad. Bounds: 4 times those.
  const double sigma_f = std::max(r.sigma_px[0], r.sigma_px[1]);
  const double sigma_c = std::max(r.sigma_px[2], r.sigma_px[3]);
  CHECK(e_mm < 4 * 550 * sigma_f / cam.fx_px + 0.05);
  CHECK(e_deg < rad_to_deg(4 * sigma_c / cam.fx_px));
  CHECK(r.pose_spread_mm < 5);

  std::vector<CameraView> few(views.begin(), views.begin() + 4);
  CHECK_THROWS_AS(calibrate_camera_checkerboard(few, geometry(board), cam.width_px, cam.height_px),
                  CalibrationRefused);
  auto wrong = views;
  wrong[2].corners_px.pop_back();
  CHECK_THROWS_AS(calibrate_camera_checkerboard(wrong, geometry(board), cam.width_px, cam.height_px),
                  GeometryError);
  // The wrong square size: the corners no longer fit one camera.
  CheckerboardGeometry g = geometry(board);
  g.square_mm = 30;
  const auto scaled = calibrate_camera_checkerboard(views, g, cam.width_px, cam.height_px);
  CHECK(translation_distance_mm(scaled.T_base_camera, cam.T_base_camera) > 20);
}
