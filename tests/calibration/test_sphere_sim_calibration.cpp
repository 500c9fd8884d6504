// Scanner-to-flange calibration against simulator truth: sessions from the simulated sphere
// (scanner model's fan, dropouts, noise 0.012 mm, outliers, quantisation) with a true mount 1.5
// mm / 0.8 deg off the nominal one of config/sim-cell.yaml.
//
// Error bound: the solver's covariance sigma^2 (J^T W J)^-1, sigma from the residuals, predicts
// the error of the mount from the noise. Per run we require the rotation error (deg) and the
// translation error (mm) below 4 times their predicted standard deviation (3 axes summed in
// quadrature): a Gaussian estimate exceeds that less than once in 10^3 runs. The fixed seeds make
// each run reproducible. At noise 0.012 mm the default session (13 stations, 65 profiles) predicts
// sigma ~0.0024 mm / 0.0008 deg, so we also require the absolute 0.01 mm / 0.005 deg
// (bench/calibration measured at most 0.0029 mm / 0.0011 deg over 10 seeds).
#include <catch2/catch.hpp>

#include <cmath>

#include "core/calibration/sphere_hand_eye.h"
#include "sim_hal/calibration/sphere_session_sim.h"
#include "sim_hal/scanner/laser_scanner_model.h"

using namespace pelletcell;

namespace {

const KukaFrame kNominal{0, 0, 60, 90, 0, 0};  // config/sim-cell.yaml scanner.T_flange_sensor

ScannerSpec spec_with_noise(double sigma) {
  ScannerSpec s = scancontrol_29xx_100_spec();
  s.noise_sigma_mm = sigma;
  return s;
}

SphereCalibrationOptions options(const KukaFrame& start, double radius) {
  SphereCalibrationOptions o;
  o.sphere_radius_mm = radius;
  o.initial_T_flange_sensor = start;
  return o;
}

struct Errors {
  double mm, deg, sigma_mm, sigma_deg;
};

Errors errors(const SphereCalibrationResult& r, const KukaFrame& truth) {
  const Eigen::Isometry3d T = to_isometry(truth);
  return {translation_distance_mm(r.T_flange_sensor, T), rotation_distance_deg(r.T_flange_sensor, T),
          std::hypot(r.mount_sigma[0], r.mount_sigma[1], r.mount_sigma[2]),
          std::hypot(r.rotation_sigma_deg[0], r.rotation_sigma_deg[1], r.rotation_sigma_deg[2])};
}

}  // namespace

TEST_CASE("sim sphere: the fit converges to the true mount from the nominal one",
          "[calibration][sim]") {
  for (const std::uint64_t seed : {1u, 2u, 3u}) {
    const KukaFrame truth = offset_mount(kNominal, 1.5, 0.8, seed);
    const SphereTarget target;
    const auto session =
        simulate_sphere_session(spec_with_noise(0.012), truth, target, SphereSessionPlan{}, seed);
    const auto r = calibrate_scanner_sphere(session.profiles, options(kNominal, target.radius_mm));
    const Errors e = errors(r, truth);
    INFO("seed " << seed << "\n" << describe(r) << "error " << e.mm << " mm " << e.deg << " deg");
    CHECK(e.mm < 4 * e.sigma_mm);
    CHECK(e.deg < 4 * e.sigma_deg);
    CHECK(e.mm < 0.01);
    CHECK(e.deg < 0.005);
    CHECK((r.center_base_mm - target.center_base_mm).norm() < 0.01);
    // The noise is along the ray; its part along the sphere normal is sigma * cos(incidence).
    CHECK(r.rms_mm < 0.012);
    CHECK(r.rms_mm > 0.5 * 0.012);
    CHECK(r.max_mount_correlation < 0.8);
    // The start really was off.
    CHECK(translation_distance_mm(to_isometry(kNominal), to_isometry(truth)) == Approx(1.5));
  }
}

TEST_CASE("sim sphere: perturbed starts reach the same minimum", "[calibration][sim]") {
  const KukaFrame truth = offset_mount(kNominal, 1.5, 0.8, 4);
  const SphereTarget target;
  const auto session = simulate_sphere_session(spec_with_noise(0.012), truth, target, SphereSessionPlan{}, 4);
  const auto ref = calibrate_scanner_sphere(session.profiles, options(kNominal, target.radius_mm));
  for (const std::uint64_t seed : {11u, 12u, 13u, 14u, 15u}) {
    // 5 mm and 3 deg from the truth in random directions.
    const KukaFrame start = offset_mount(truth, 5.0, 3.0, seed);
    const auto r = calibrate_scanner_sphere(session.profiles, options(start, target.radius_mm));
    INFO("start seed " << seed);
    CHECK(translation_distance_mm(r.T_flange_sensor, ref.T_flange_sensor) < 1e-5);
    CHECK(rotation_distance_deg(r.T_flange_sensor, ref.T_flange_sensor) < 1e-6);
  }
}

TEST_CASE("sim sphere: degenerate sessions are refused", "[calibration][sim]") {
  const KukaFrame truth = offset_mount(kNominal, 1.5, 0.8, 5);
  const SphereTarget target;
  SECTION("only rotations about the vertical") {
    SphereSessionPlan plan;
    plan.tilts_deg = {0, 0, 0, 0, 0, 0, 0, 0};  // 8 stations straight down, turned about z
    const auto s = simulate_sphere_session(spec_with_noise(0.012), truth, target, plan, 5);
    CHECK_THROWS_AS(calibrate_scanner_sphere(s.profiles, options(kNominal, target.radius_mm)),
                    CalibrationRefused);
  }
  SECTION("one station only") {
    SphereSessionPlan plan;
    plan.tilts_deg = {20};
    plan.azimuths = 1;
    plan.profiles_per_station = 9;
    const auto s = simulate_sphere_session(spec_with_noise(0.012), truth, target, plan, 5);
    CHECK_THROWS_AS(calibrate_scanner_sphere(s.profiles, options(kNominal, target.radius_mm)),
                    CalibrationRefused);
  }
  SECTION("too few profiles") {
    SphereSessionPlan plan;
    plan.tilts_deg = {25};
    plan.azimuths = 5;
    plan.profiles_per_station = 1;
    const auto s = simulate_sphere_session(spec_with_noise(0.012), truth, target, plan, 5);
    CHECK_THROWS_WITH(calibrate_scanner_sphere(s.profiles, options(kNominal, target.radius_mm)),
                      Catch::Contains("at least 6 profiles"));
  }
}

TEST_CASE("sim sphere: the mount error grows with the sensor noise", "[calibration][sim]") {
  // Noise 0.003 .. 0.048 mm (x16). Three seeds per level; the covariance must scale with the
  // noise and the actual error must follow it (normalised error near 1, not near 0 or 10).
  const double levels[] = {0.003, 0.012, 0.048};
  double mean_err[3] = {}, mean_sigma[3] = {};
  double normalised_sum = 0;
  int runs = 0;
  for (int l = 0; l < 3; ++l) {
    for (const std::uint64_t seed : {21u, 22u, 23u}) {
      const KukaFrame truth = offset_mount(kNominal, 1.5, 0.8, seed);
      const SphereTarget target;
      const auto s = simulate_sphere_session(spec_with_noise(levels[l]), truth, target, SphereSessionPlan{}, seed);
      const auto r = calibrate_scanner_sphere(s.profiles, options(kNominal, target.radius_mm));
      const Errors e = errors(r, truth);
      mean_err[l] += e.deg / 3;
      mean_sigma[l] += e.sigma_deg / 3;
      normalised_sum += e.deg / e.sigma_deg;
      ++runs;
    }
  }
  INFO("rotation error deg: " << mean_err[0] << " " << mean_err[1] << " " << mean_err[2]
       << ", predicted sigma: " << mean_sigma[0] << " " << mean_sigma[1] << " " << mean_sigma[2]);
  // Quantisation (0.005 mm steps, 0.0014 mm rms) adds a floor under the lowest level.
  CHECK(mean_sigma[1] / mean_sigma[0] == Approx(4).epsilon(0.25));
  CHECK(mean_sigma[2] / mean_sigma[1] == Approx(4).epsilon(0.15));
  CHECK(mean_err[2] > 4 * mean_err[0]);
  CHECK(mean_err[2] > mean_err[1]);
  // |error| / sigma of a 3-D Gaussian error has mean ~0.92.
  CHECK(normalised_sum / runs > 0.3);
  CHECK(normalised_sum / runs < 2.0);
}

TEST_CASE("sim sphere: held-out stations are predicted", "[calibration][sim]") {
  const KukaFrame truth = offset_mount(kNominal, 1.5, 0.8, 6);
  const SphereTarget target;
  const auto s = simulate_sphere_session(spec_with_noise(0.012), truth, target, SphereSessionPlan{}, 6);
  std::vector<SphereProfile> fit, held;
  for (std::size_t i = 0; i < s.profiles.size(); ++i)
    (s.station_of_profile[i] % 3 == 2 ? held : fit).push_back(s.profiles[i]);
  const auto r = calibrate_scanner_sphere(fit, options(kNominal, target.radius_mm));
  const auto check = check_sphere_prediction(r, held, target.radius_mm);
  CHECK(check.points > 1000);
  CHECK(check.rms_mm < 1.3 * 0.012);
  CHECK(check.center_shift_mm < 0.01);
  // The nominal mount, 1.5 mm / 0.8 deg off, mispredicts the held-out points.
  auto nominal = r;
  nominal.T_flange_sensor = to_isometry(kNominal);
  CHECK(check_sphere_prediction(nominal, held, target.radius_mm).rms_mm > 0.3);
}
