// Board-on-flange hand-eye (AX = ZB) against simulator truth: the sim cell's camera (1400 px,
// 1280 x 1024, T_base_camera (500, 0, 900, 0, 0, 180)) fixed, the board held at a true
// T_flange_board 5 mm / 3 deg off its drawing value, views from plan_board_views (450-650 mm
// away, tilted per row, turned up to 60 deg about the normal); the camera's board pose and the
// robot's flange pose with Gaussian errors per axis. Columns: T_base_camera and T_flange_board
// error (mm / deg, mean / max over seeds), the covariance's sigma (mean), board point RMS,
// refusals. Not a test: it prints a table.
//   build-x/bench/calibration/board_hand_eye_bench [seeds]
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "core/calibration/board_hand_eye.h"
#include "sim_hal/calibration/board_hand_eye_sim.h"

using namespace pelletcell;

namespace {
struct Row {
  std::string name;
  int views;
  double min_tilt, max_tilt;
  BoardHandEyeErrors errors;
};
struct MeanMax {
  double sum = 0, max = 0;
  void add(double v) {
    sum += v;
    max = std::max(max, v);
  }
};
}  // namespace

int main(int argc, char** argv) {
  const int seeds = argc > 1 ? std::max(1, std::atoi(argv[1])) : 100;
  const sim::CameraModel cam = sim_cell_camera();
  const Eigen::Isometry3d X = to_isometry({-95.2, -60.1, 13.4, 1.8, -2.0, 1.1});
  const std::vector<Eigen::Vector3d> q{{0, 0, 0}, {200, 0, 0}, {0, 125, 0}, {200, 125, 0}, {100, 62.5, 0}};
  const BoardHandEyeErrors typical{0.1, 0.02, 0.03, 0.01};
  const std::vector<Row> rows = {
      {"views", 5, 10, 30, typical},          {"default", 10, 10, 30, typical},
      {"views", 20, 10, 30, typical},         {"tilt", 10, 5, 10, typical},
      {"tilt", 10, 20, 45, typical},          {"camera only", 10, 10, 30, {0.1, 0.02, 0, 0}},
      {"robot only", 10, 10, 30, {0, 0, 0.03, 0.01}}, {"camera x3", 10, 10, 30, {0.3, 0.06, 0.03, 0.01}},
  };
  std::printf("board hand-eye, %d seeds per row\n", seeds);
  std::printf("%-12s %5s %-9s %-19s | %-15s | %-15s | %-15s | %-15s | %-23s | %6s | %s\n", "row", "views", "tilt deg",
              "cam mm/deg rob mm/deg", "camera mm mn/mx", "camera deg mn/mx", "board mm mn/mx", "board deg mn/mx",
              "sigma cam mm/deg brd mm/deg", "rms mm", "refused");
  for (const Row& row : rows) {
    BoardViewPlan plan;
    plan.views = row.views;
    plan.min_tilt_deg = row.min_tilt;
    plan.max_tilt_deg = row.max_tilt;
    MeanMax cmm, cdeg, bmm, bdeg;
    double s_cmm = 0, s_cdeg = 0, s_bmm = 0, s_bdeg = 0, rms = 0;
    int n = 0, refused = 0;
    for (int s = 1; s <= seeds; ++s) {
      const auto sim = simulate_board_hand_eye(cam, CheckerboardTarget{}, plan, X, row.errors, static_cast<std::uint64_t>(s));
      try {
        const auto r = calibrate_board_hand_eye(sim.T_base_flange, sim.T_camera_board, q);
        cmm.add(translation_distance_mm(r.T_base_camera, cam.T_base_camera));
        cdeg.add(rotation_distance_deg(r.T_base_camera, cam.T_base_camera));
        bmm.add(translation_distance_mm(r.T_flange_board, X));
        bdeg.add(rotation_distance_deg(r.T_flange_board, X));
        s_cmm += r.camera_sigma_mm;
        s_cdeg += r.camera_sigma_deg;
        s_bmm += r.board_sigma_mm;
        s_bdeg += r.board_sigma_deg;
        rms += r.rms_mm;
        ++n;
      } catch (const CalibrationRefused&) {
        ++refused;
      }
    }
    const double d = std::max(1, n);
    std::printf("%-12s %5d %3.0f-%-5.0f %4.2f/%4.2f %4.2f/%4.2f | %6.3f / %6.3f | %6.4f / %6.4f | %6.3f / %6.3f | "
                "%6.4f / %6.4f | %5.3f/%6.4f %5.3f/%6.4f | %6.3f | %d\n",
                row.name.c_str(), row.views, row.min_tilt, row.max_tilt, row.errors.camera_mm, row.errors.camera_deg,
                row.errors.robot_mm, row.errors.robot_deg, cmm.sum / d, cmm.max, cdeg.sum / d, cdeg.max, bmm.sum / d,
                bmm.max, bdeg.sum / d, bdeg.max, s_cmm / d, s_cdeg / d, s_bmm / d, s_bdeg / d, rms / d, refused);
  }
  return 0;
}
