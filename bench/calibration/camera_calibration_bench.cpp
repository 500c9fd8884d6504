// Camera calibration (intrinsics + T_base_camera from checkerboards) against the simulated
// camera's truth (config/sim-cell.yaml's camera: fx = fy = 1400, cx 640, cy 512, T_base_camera
// (500, 0, 900, 0, 0, 180); 9 x 6 inner corners, 25 mm squares). Each row: number of views,
// grey noise of the rendered images, and an error of the board pose the robot reports (a
// Gaussian translation and rotation per axis, per view). Columns: intrinsics error (largest of
// fx fy cx cy, px) mean / max over seeds, OpenCV's sigma of the same, reprojection RMS, pose
// error mm / deg mean / max, time to find the corners per view and to calibrate. Not a test.
//   build-x/bench/calibration/camera_calibration_bench [seeds]
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "core/calibration/camera_calibration.h"
#include "sim_hal/calibration/camera_session_sim.h"

using namespace pelletcell;

namespace {

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

struct Found {
  std::vector<CameraView> views;
  double find_ms = 0;  // per view
};

Found render_and_find(const sim::CameraModel& cam, const CheckerboardTarget& board, int n, double noise,
                      std::uint64_t seed) {
  BoardViewPlan plan;
  plan.views = n;
  Found f;
  const CheckerboardGeometry g{board.inner_cols, board.inner_rows, board.square_mm};
  double ms = 0;
  for (const auto& v : simulate_camera_views(cam, board, plan, noise, seed)) {
    const auto t0 = std::chrono::steady_clock::now();
    const auto c = find_checkerboard_corners(v.image, cam.width_px, cam.height_px, g);
    ms += ms_since(t0);
    if (c) f.views.push_back({*c, v.T_base_board});
  }
  f.find_ms = ms / n;
  return f;
}

struct Row {
  std::string name;
  int views;
  double noise;
  double board_mm, board_deg;
};

struct Acc {
  double sum_i = 0, max_i = 0, sig = 0, rms = 0, sum_mm = 0, max_mm = 0, sum_deg = 0, max_deg = 0;
  double find_ms = 0, cal_ms = 0;
  int n = 0, missing = 0;
};

}  // namespace

int main(int argc, char** argv) {
  const int seeds = argc > 1 ? std::max(1, std::atoi(argv[1])) : 3;
  const auto cam = sim_cell_camera();
  const CheckerboardTarget board;
  const CheckerboardGeometry g{board.inner_cols, board.inner_rows, board.square_mm};
  const std::vector<Row> rows = {{"views", 5, 2, 0, 0},         {"views (default)", 10, 2, 0, 0},
                                 {"views", 20, 2, 0, 0},        {"noise", 10, 0, 0, 0},
                                 {"noise", 10, 8, 0, 0},        {"board pose .1mm/.02deg", 10, 2, 0.1, 0.02},
                                 {"board pose .5mm/.1deg", 10, 2, 0.5, 0.1}};
  std::vector<Acc> acc(rows.size());
  for (int s = 1; s <= seeds; ++s) {
    const auto seed = static_cast<std::uint64_t>(s);
    // One render of 20 views at noise 2 serves the rows at noise 2 (as prefixes).
    const Found base = render_and_find(cam, board, 20, 2, seed);
    const Found clean = render_and_find(cam, board, 10, 0, seed);
    const Found noisy = render_and_find(cam, board, 10, 8, seed);
    for (std::size_t k = 0; k < rows.size(); ++k) {
      const Row& row = rows[k];
      const Found& src = row.noise == 0 ? clean : row.noise == 8 ? noisy : base;
      std::vector<CameraView> views(src.views.begin(),
                                    src.views.begin() + std::min<std::size_t>(src.views.size(), row.views));
      acc[k].missing += row.views - static_cast<int>(views.size());
      std::mt19937_64 rng(seed * 77 + k);
      std::normal_distribution<double> gauss(0, 1);
      for (auto& v : views) {
        if (row.board_mm == 0 && row.board_deg == 0) continue;
        const Eigen::Vector3d w(gauss(rng), gauss(rng), gauss(rng));
        Eigen::Isometry3d E = Eigen::Isometry3d::Identity();
        E.linear() = Eigen::AngleAxisd(deg_to_rad(row.board_deg) * w.norm(), w.normalized()).toRotationMatrix();
        E.translation() = row.board_mm * Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng));
        v.T_base_board = v.T_base_board * E;
      }
      const auto t0 = std::chrono::steady_clock::now();
      const auto r = calibrate_camera_checkerboard(views, g, cam.width_px, cam.height_px);
      Acc& a = acc[k];
      a.cal_ms += ms_since(t0);
      a.find_ms += src.find_ms;
      const double ei = std::max({std::abs(r.fx_px - cam.fx_px), std::abs(r.fy_px - cam.fy_px),
                                  std::abs(r.cx_px - cam.cx_px), std::abs(r.cy_px - cam.cy_px)});
      a.sum_i += ei;
      a.max_i = std::max(a.max_i, ei);
      a.sig += std::max({r.sigma_px[0], r.sigma_px[1], r.sigma_px[2], r.sigma_px[3]});
      a.rms += r.rms_px;
      const double emm = translation_distance_mm(r.T_base_camera, cam.T_base_camera);
      const double edeg = rotation_distance_deg(r.T_base_camera, cam.T_base_camera);
      a.sum_mm += emm;
      a.max_mm = std::max(a.max_mm, emm);
      a.sum_deg += edeg;
      a.max_deg = std::max(a.max_deg, edeg);
      ++a.n;
    }
  }
  std::printf("camera 1280x1024 f 1400 px, board 9x6 x 25 mm at 450-650 mm tilted 10-30 deg, %d seeds per row\n",
              seeds);
  std::printf("%-24s %5s %5s | %-15s | %8s | %6s | %-15s | %-15s | %7s %7s | %s\n", "row", "views", "noise",
              "intr px mean/max", "sigma px", "rms px", "pose mm mn/mx", "pose deg mn/mx", "find ms",
              "cal ms", "not found");
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const Acc& a = acc[k];
    const double n = a.n;
    std::printf("%-24s %5d %5.0f | %6.3f / %6.3f | %8.3f | %6.3f | %6.3f / %6.3f | %6.4f / %6.4f | %7.0f %7.0f | %d\n",
                rows[k].name.c_str(), rows[k].views, rows[k].noise, a.sum_i / n, a.max_i, a.sig / n, a.rms / n,
                a.sum_mm / n, a.max_mm, a.sum_deg / n, a.max_deg, a.find_ms / n, a.cal_ms / n, a.missing);
  }
  return 0;
}
