// Sphere calibration of the scanner mount against simulator truth. Each row: a session plan and
// sensor noise, `seeds` runs with a true mount 1.5 mm / 0.8 deg off the nominal one (a new offset
// direction per seed), fitted from the nominal mount. Columns: mount error (translation of the
// sensor origin and of the point 240 mm in front of it, mid measuring range, mm; rotation, deg),
// mean and max over seeds; the covariance prediction of the
// same (mean); fit RMS; the held-out check on a separate session (other stations, tilts 15 and
// 30 deg) that the fit never saw. Not a test: it prints a table.
//   build-x/bench/calibration/sphere_calibration_bench [seeds]
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "core/calibration/sphere_hand_eye.h"
#include "sim_hal/calibration/sphere_session_sim.h"
#include "sim_hal/scanner/laser_scanner_model.h"

using namespace pelletcell;

namespace {

const KukaFrame kNominal{0, 0, 60, 90, 0, 0};

struct Row {
  std::string name;
  SphereSessionPlan plan;
  double noise_mm;
};

SphereSessionPlan plan_with(int azimuths, double robot_mm = 0, double robot_deg = 0,
                            double lateral = -1, double range = -1) {
  SphereSessionPlan p;
  if (lateral >= 0) p.lateral_spread_mm = lateral;
  if (range >= 0) p.range_spread_mm = range;
  p.azimuths = azimuths;
  p.flange_error_mm = robot_mm;
  p.flange_error_deg = robot_deg;
  return p;
}

}  // namespace

int main(int argc, char** argv) {
  const int seeds = argc > 1 ? std::max(1, std::atoi(argv[1])) : 10;
  std::vector<Row> rows;
  for (const int az : {2, 3, 4, 6, 8}) rows.push_back({"poses", plan_with(az), 0.012});
  for (const double n : {0.003, 0.012, 0.05, 0.1}) rows.push_back({"noise", plan_with(6), n});
  rows.push_back({"robot .05mm/.01deg", plan_with(6, 0.05, 0.01), 0.012});
  rows.push_back({"robot .2mm/.05deg", plan_with(6, 0.2, 0.05), 0.012});
  rows.push_back({"aim +-8/+-15 mm", plan_with(6, 0, 0, 8, 15), 0.012});
  rows.push_back({"aim +-2/+-4 mm", plan_with(6, 0, 0, 2, 4), 0.012});

  SphereSessionPlan held_plan;
  held_plan.tilts_deg = {15, 30};
  held_plan.azimuths = 5;

  std::printf("sphere r 12.7 mm, true mount 1.5 mm / 0.8 deg off nominal, %d seeds per row\n", seeds);
  std::printf("%-20s %5s %4s %4s %6s | %-15s | %-15s | %-15s | %-15s | %6s | %-15s | %5s\n", "row",
              "noise", "stat", "prof", "points", "origin mm mn/mx", "z=240 mm mn/mx", "deg mean/max",
              "sigma mm/deg", "rms mm", "held rms/centre", "ms");
  for (const Row& row : rows) {
    ScannerSpec spec = scancontrol_29xx_100_spec();
    spec.noise_sigma_mm = row.noise_mm;
    double sum_mm = 0, max_mm = 0, sum_deg = 0, max_deg = 0, sig_mm = 0, sig_deg = 0, rms = 0;
    double held_rms = 0, held_shift = 0, ms = 0, sum_mid = 0, max_mid = 0;
    int stations = 0, profiles = 0, points = 0, refused = 0;
    for (int s = 1; s <= seeds; ++s) {
      const auto seed = static_cast<std::uint64_t>(s);
      const KukaFrame truth = offset_mount(kNominal, 1.5, 0.8, seed);
      const SphereTarget target;
      const auto session = simulate_sphere_session(spec, truth, target, row.plan, seed);
      SphereSessionPlan hp = held_plan;
      hp.flange_error_mm = row.plan.flange_error_mm;
      hp.flange_error_deg = row.plan.flange_error_deg;
      const auto held = simulate_sphere_session(spec, truth, target, hp, seed + 1000);
      SphereCalibrationOptions o;
      o.sphere_radius_mm = target.radius_mm;
      o.initial_T_flange_sensor = kNominal;
      const auto t0 = std::chrono::steady_clock::now();
      try {
        const auto r = calibrate_scanner_sphere(session.profiles, o);
        ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
        const double e_mm = translation_distance_mm(r.T_flange_sensor, to_isometry(truth));
        const double e_deg = rotation_distance_deg(r.T_flange_sensor, to_isometry(truth));
        const Eigen::Vector3d mid(0, 0, 0.5 * (spec.z_min_mm + spec.z_max_mm));
        const double e_mid = (r.T_flange_sensor * mid - to_isometry(truth) * mid).norm();
        sum_mid += e_mid;
        max_mid = std::max(max_mid, e_mid);
        sum_mm += e_mm;
        sum_deg += e_deg;
        max_mm = std::max(max_mm, e_mm);
        max_deg = std::max(max_deg, e_deg);
        sig_mm += std::hypot(r.mount_sigma[0], r.mount_sigma[1], r.mount_sigma[2]);
        sig_deg += std::hypot(r.rotation_sigma_deg[0], r.rotation_sigma_deg[1], r.rotation_sigma_deg[2]);
        rms += r.rms_mm;
        const auto c = check_sphere_prediction(r, held.profiles, target.radius_mm);
        held_rms += c.rms_mm;
        held_shift += c.center_shift_mm;
        stations = session.stations;
        profiles = r.profiles_used;
        points = r.points_used;
      } catch (const CalibrationRefused& e) {
        ++refused;
        std::fprintf(stderr, "%s seed %d refused: %s\n", row.name.c_str(), s, e.what());
      }
    }
    const int ok = seeds - refused;
    if (ok == 0) {
      std::printf("%-20s %5.3f   all %d runs refused (correlation or rank)\n", row.name.c_str(), row.noise_mm, seeds);
      continue;
    }
    std::printf("%-20s %5.3f %4d %4d %6d | %6.4f / %6.4f | %6.4f / %6.4f | %6.4f / %6.4f | %6.4f / %6.4f | %6.4f | %6.4f / %6.4f | %5.1f%s\n",
                row.name.c_str(), row.noise_mm, stations, profiles, points, sum_mm / ok, max_mm,
                sum_mid / ok, max_mid, sum_deg / ok, max_deg, sig_mm / ok, sig_deg / ok, rms / ok, held_rms / ok,
                held_shift / ok, ms / ok, refused ? " (some refused)" : "");
  }
  return 0;
}
