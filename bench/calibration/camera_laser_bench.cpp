// Camera to laser (Zhang & Pless) against simulator truth: the scanner held still at one flange
// pose, T_camera_sensor = T_base_camera^-1 T_base_flange T_flange_sensor with the sim cell's
// camera (500, 0, 900, 0, 0, 180) and mount (0, 0, 60, 90, 0, 0), flange (520, -160, 610, 10,
// -15, 170); the board at 200-280 mm along the sensor axis, tilted up to 35 deg. Each row: views,
// range noise, the camera's plane error per view (normal tilt deg / shift mm, Gaussian). Columns:
// pose error (sensor origin mm, rotation deg) mean / max over seeds, the covariance's sigma
// (3D, mean), point-to-plane RMS, refusals. The second table is what `pelletctl
// calibrate-camera-laser` fits: sessions of simulate_camera_laser_session (the robot carries the
// scanner to a new pose per view, true mount 1.5 mm / 0.8 deg off nominal, planes carried into
// the flange frame), with the robot's pose error per view as a further column; the error is of
// T_flange_sensor. Not a test: it prints tables.
//   build-x/bench/calibration/camera_laser_bench [seeds]
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "core/calibration/camera_laser.h"
#include "core/calibration/camera_laser_session_json.h"
#include "sim_hal/calibration/camera_laser_session_sim.h"
#include "sim_hal/calibration/camera_laser_sim.h"
#include "sim_hal/calibration/sphere_session_sim.h"

using namespace pelletcell;

namespace {
struct Row {
  std::string name;
  int views;
  double noise_mm, plane_deg, plane_mm;
  double robot_mm = 0, robot_deg = 0;  // session rows only
};

struct Stats {
  double st = 0, mt = 0, sr = 0, mr = 0, sig_t = 0, sig_r = 0, rms = 0;
  int n = 0, refused = 0;
  void add(const CameraLaserResult& r, const Eigen::Isometry3d& truth) {
    const double et = translation_distance_mm(r.T_A_sensor, truth), er = rotation_distance_deg(r.T_A_sensor, truth);
    st += et;
    mt = std::max(mt, et);
    sr += er;
    mr = std::max(mr, er);
    sig_t += std::sqrt(r.sigma[0] * r.sigma[0] + r.sigma[1] * r.sigma[1] + r.sigma[2] * r.sigma[2]);
    sig_r += std::sqrt(r.sigma[3] * r.sigma[3] + r.sigma[4] * r.sigma[4] + r.sigma[5] * r.sigma[5]);
    rms += r.rms_mm;
    ++n;
  }
  void print(const Row& row, bool robot) const {
    const double d = std::max(1, n);
    std::printf("%-16s %5d %6.3f %4.2f/%5.2f ", row.name.c_str(), row.views, row.noise_mm, row.plane_deg, row.plane_mm);
    if (robot) std::printf("%4.2f/%5.3f ", row.robot_mm, row.robot_deg);
    std::printf("| %6.4f / %6.4f | %6.4f / %6.4f | %6.4f / %6.4f | %7.4f | %d\n", st / d, mt, sr / d, mr,
                sig_t / d, sig_r / d, rms / d, refused);
  }
};
}  // namespace

int main(int argc, char** argv) {
  const int seeds = argc > 1 ? std::max(1, std::atoi(argv[1])) : 100;
  const Eigen::Isometry3d truth = to_isometry({500, 0, 900, 0, 0, 180}).inverse() *
                                  to_isometry({520, -160, 610, 10, -15, 170}) * to_isometry({0, 0, 60, 90, 0, 0});
  const std::vector<Row> rows = {
      {"views", 5, 0.012, 0, 0},          {"views (default)", 8, 0.012, 0, 0}, {"views", 20, 0.012, 0, 0},
      {"range noise", 8, 0.05, 0, 0},     {"plane error", 8, 0.012, 0.01, 0.02},
      {"plane error", 8, 0.012, 0.02, 0.05}, {"plane error", 20, 0.012, 0.02, 0.05},
      {"plane error", 8, 0.012, 0.05, 0.1},
  };
  std::printf("camera-laser, %d seeds per row\n", seeds);
  std::printf("%-16s %5s %6s %-10s | %-15s | %-15s | %-15s | %7s | %s\n", "row", "views", "noise", "plane d/mm",
              "pose mm mn/mx", "pose deg mn/mx", "sigma mm/deg", "rms mm", "refused");
  for (const Row& row : rows) {
    LaserBoardPlan plan;
    plan.views = row.views;
    plan.noise_mm = row.noise_mm;
    plan.plane_error_deg = row.plane_deg;
    plan.plane_error_mm = row.plane_mm;
    Stats st;
    for (int s = 1; s <= seeds; ++s) {
      std::vector<LaserPlaneView> views;
      for (const auto& v : simulate_laser_board_views(truth, plan, static_cast<std::uint64_t>(s))) views.push_back(v.view);
      try {
        st.add(calibrate_camera_laser(views), truth);
      } catch (const CalibrationRefused&) {
        ++st.refused;
      }
    }
    st.print(row, false);
  }

  const std::vector<Row> session_rows = {
      {"session views", 5, 0.012, 0, 0},          {"session (cli)", 10, 0.012, 0, 0},
      {"session views", 20, 0.012, 0, 0},         {"plane error", 10, 0.012, 0.01, 0.02},
      {"plane error", 10, 0.012, 0.02, 0.05},     {"plane error", 20, 0.012, 0.02, 0.05},
      {"robot error", 10, 0.012, 0, 0, 0.03, 0.01}, {"plane + robot", 10, 0.012, 0.01, 0.02, 0.03, 0.01},
  };
  std::printf("\ncalibrate-camera-laser sessions (T_flange_sensor), %d seeds per row\n", seeds);
  std::printf("%-16s %5s %6s %-10s %-10s | %-15s | %-15s | %-15s | %7s | %s\n", "row", "views", "noise", "plane d/mm",
              "robot mm/d", "pose mm mn/mx", "pose deg mn/mx", "sigma mm/deg", "rms mm", "refused");
  const KukaFrame camera{500, 0, 900, 0, 0, 180}, nominal{0, 0, 60, 90, 0, 0};
  for (const Row& row : session_rows) {
    CameraLaserSessionPlan plan;
    plan.views = row.views;
    plan.board.noise_mm = row.noise_mm;
    plan.board.plane_error_deg = row.plane_deg;
    plan.board.plane_error_mm = row.plane_mm;
    plan.flange_error_mm = row.robot_mm;
    plan.flange_error_deg = row.robot_deg;
    Stats st;
    for (int s = 1; s <= seeds; ++s) {
      const auto seed = static_cast<std::uint64_t>(s);
      const KukaFrame mount = offset_mount(nominal, 1.5, 0.8, seed);
      try {
        st.add(calibrate_camera_laser(flange_frame_views(simulate_camera_laser_session(camera, mount, plan, seed).session)),
               to_isometry(mount));
      } catch (const CalibrationRefused&) {
        ++st.refused;
      }
    }
    st.print(row, true);
  }
  return 0;
}
