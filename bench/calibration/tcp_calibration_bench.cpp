// TCP by the pivot method against simulator truth: a true TCP 2 mm off config/sim-cell.yaml's
// gripper.T_flange_tcp (80, 0, 150) in a new direction per seed, the tip touching (600, 150, 50)
// from the plan's orientations (the first straight down, the others tilted at evenly spread
// azimuths, each turned about the tool axis). Each row: number of poses, tilt, touch error (per
// axis), robot pose error (per axis, translation / rotation). Columns: TCP error (mm) mean / max
// over seeds, the covariance's sigma (3D, mean), condition number, residual RMS, and the
// held-out RMS on 6 other poses (tilt 20 deg) the fit never saw. Not a test: it prints a table.
//   build-x/bench/calibration/tcp_calibration_bench [seeds]
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "core/calibration/tcp_pivot.h"
#include "sim_hal/calibration/tcp_session_sim.h"

using namespace pelletcell;

namespace {

struct Row {
  std::string name;
  int poses;
  double tilt_deg, touch_mm, robot_mm, robot_deg;
};

}  // namespace

int main(int argc, char** argv) {
  const int seeds = argc > 1 ? std::max(1, std::atoi(argv[1])) : 200;
  const KukaFrame nominal{80, 0, 150, 0, 0, 0};
  const std::vector<Row> rows = {
      {"poses", 4, 30, 0.02, 0.03, 0.01},         {"poses", 6, 30, 0.02, 0.03, 0.01},
      {"poses (default)", 8, 30, 0.02, 0.03, 0.01}, {"poses", 12, 30, 0.02, 0.03, 0.01},
      {"poses", 20, 30, 0.02, 0.03, 0.01},        {"tilt", 8, 5, 0.02, 0.03, 0.01},
      {"tilt", 8, 10, 0.02, 0.03, 0.01},          {"tilt", 8, 20, 0.02, 0.03, 0.01},
      {"tilt", 8, 45, 0.02, 0.03, 0.01},          {"touch only", 8, 30, 0.005, 0, 0},
      {"touch only", 8, 30, 0.02, 0, 0},          {"touch only", 8, 30, 0.1, 0, 0},
      {"robot .1mm/.05deg", 8, 30, 0.02, 0.1, 0.05}, {"robot .3mm/.1deg", 8, 30, 0.02, 0.3, 0.1},
  };
  std::printf("pivot TCP, true TCP 2 mm off (80, 0, 150), %d seeds per row; errors per axis (Gaussian)\n", seeds);
  std::printf("%-18s %5s %5s %6s %-11s | %-15s | %8s | %6s | %7s | %-15s | %s\n", "row", "poses", "tilt",
              "touch", "robot mm/d", "TCP mm mean/max", "sigma mm", "cond", "rms mm", "held rms mn/mx",
              "refused");
  for (const Row& row : rows) {
    TcpSessionPlan plan;
    plan.poses = row.poses;
    plan.tilt_deg = row.tilt_deg;
    plan.touch_error_mm = row.touch_mm;
    plan.flange_error_mm = row.robot_mm;
    plan.flange_error_deg = row.robot_deg;
    TcpSessionPlan held_plan = plan;
    held_plan.poses = 6;
    held_plan.tilt_deg = 20;
    held_plan.roll_step_deg = 41;
    TcpPivotOptions o;
    o.max_condition = 1e6;  // report the weak and noisy sets instead of refusing them
    o.max_rms_mm = 1e9;
    double sum = 0, mx = 0, sig = 0, cond = 0, rms = 0, hsum = 0, hmax = 0;
    int n = 0, refused = 0;
    for (int s = 1; s <= seeds; ++s) {
      const auto seed = static_cast<std::uint64_t>(s);
      const KukaFrame truth = offset_tcp(nominal, 2.0, seed);
      const auto session = simulate_tcp_session(truth, plan, seed);
      const auto held = simulate_tcp_session(truth, held_plan, seed + 100000);
      try {
        calibrate_tcp_pivot(session.T_base_flange);  // default limits: would it be refused?
      } catch (const CalibrationRefused&) {
        ++refused;
      }
      const auto r = calibrate_tcp_pivot(session.T_base_flange, o);
      const double e = (r.p_flange_tcp_mm - to_isometry(truth).translation()).norm();
      sum += e;
      mx = std::max(mx, e);
      sig += std::sqrt(r.covariance.block<3, 3>(0, 0).trace());
      cond += r.condition;
      rms += r.rms_mm;
      const auto p = check_tcp_prediction(r.p_flange_tcp_mm, r.p_base_pivot_mm, held.T_base_flange);
      hsum += p.rms_mm;
      hmax = std::max(hmax, p.rms_mm);
      ++n;
    }
    std::printf("%-18s %5d %5.0f %6.3f %4.2f/%5.3f | %6.4f / %6.4f | %8.4f | %6.2f | %7.4f | %6.4f / %6.4f | %d\n",
                row.name.c_str(), row.poses, row.tilt_deg, row.touch_mm, row.robot_mm, row.robot_deg, sum / n,
                mx, sig / n, cond / n, rms / n, hsum / n, hmax, refused);
  }
  return 0;
}
