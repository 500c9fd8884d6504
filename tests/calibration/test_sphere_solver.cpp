// The sphere solver on exact synthetic circles (pure geometry, no scanner model): it must recover
// the mount that generated the data and refuse pose sets that cannot determine it.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "core/calibration/sphere_hand_eye.h"

using namespace pelletcell;

namespace {

const KukaFrame kNominal{0, 0, 60, 90, 0, 0};
const KukaFrame kTrue{1.2, -0.7, 60.6, 90.5, -0.4, 0.45};  // 1.5 mm, 0.8 deg from nominal
const Eigen::Vector3d kCenter(500, 0, 150);
constexpr double kRadius = 12.7;

// Sensor pose looking at the sphere centre, tilted by tilt about an axis at azimuth az, rolled by
// roll about the view axis, shifted by s along sensor y (the sweep), by dx along the laser line
// and by dz along the view. Without dx and dz varying, a rotation of the mount in the laser plane
// about the sphere centre would leave every point on the sphere (the solver refuses that set).
Eigen::Isometry3d sensor_pose(double tilt_deg, double az_deg, double roll_deg, double s,
                              double dx = 0, double dz = 0) {
  const Eigen::Vector3d tilt_axis(-std::sin(deg_to_rad(az_deg)), std::cos(deg_to_rad(az_deg)), 0);
  Eigen::Matrix3d R = Eigen::AngleAxisd(deg_to_rad(tilt_deg), tilt_axis).toRotationMatrix() *
                      Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitX()).toRotationMatrix() *
                      Eigen::AngleAxisd(deg_to_rad(roll_deg), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R;
  T.translation() = kCenter - R.col(2) * (250.0 + dz) + R.col(1) * s + R.col(0) * dx;
  return T;
}

// The near arc of the circle the laser plane (sensor y = 0) cuts from the sphere.
SphereProfile profile_at(const Eigen::Isometry3d& T_base_sensor, const KukaFrame& mount,
                         double noise, std::mt19937_64& rng) {
  std::normal_distribution<double> g(0, 1);
  SphereProfile p;
  p.T_base_flange = T_base_sensor * to_isometry(mount).inverse();
  const Eigen::Vector3d c = T_base_sensor.inverse() * kCenter;
  const double rho2 = kRadius * kRadius - c.y() * c.y();
  if (rho2 <= 0) return p;
  const double rho = std::sqrt(rho2);
  for (int k = -30; k <= 30; ++k) {
    const double a = deg_to_rad(2.5 * k);
    p.p_sensor_mm.emplace_back(c.x() + rho * std::sin(a) + noise * g(rng), 0,
                               c.z() - rho * std::cos(a) + noise * g(rng));
  }
  return p;
}

std::vector<SphereProfile> hemisphere(const KukaFrame& mount, double noise, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<SphereProfile> out;
  const double tilts[] = {0, 25, 40};
  int station = 0;
  for (const double tilt : tilts)
    for (int az = 0; az < (tilt == 0 ? 1 : 6); ++az, ++station) {
      const double dx = 12.0 * (station % 3 - 1), dz = 15.0 * ((station / 3) % 3 - 1);
      for (const double s : {-6.0, 0.0, 6.0})
        out.push_back(profile_at(sensor_pose(tilt, 60.0 * az, 37.0 * az + tilt, s, dx, dz), mount,
                                 noise, rng));
    }
  return out;
}

SphereCalibrationOptions options(const KukaFrame& start = kNominal) {
  SphereCalibrationOptions o;
  o.sphere_radius_mm = kRadius;
  o.initial_T_flange_sensor = start;
  return o;
}

double rot_err(const SphereCalibrationResult& r, const KukaFrame& k) {
  return rotation_distance_deg(r.T_flange_sensor, to_isometry(k));
}
double trans_err(const SphereCalibrationResult& r, const KukaFrame& k) {
  return translation_distance_mm(r.T_flange_sensor, to_isometry(k));
}

}  // namespace

TEST_CASE("sphere solver recovers the mount from exact circles", "[calibration]") {
  const auto profiles = hemisphere(kTrue, 0, 1);
  const auto r = calibrate_scanner_sphere(profiles, options());
  CHECK(trans_err(r, kTrue) < 1e-6);
  CHECK(rot_err(r, kTrue) < 1e-7);
  CHECK((r.center_base_mm - kCenter).norm() < 1e-6);
  CHECK(r.rms_mm < 1e-8);
  CHECK(r.profiles_used == static_cast<int>(profiles.size()));
  // Nominal start is 1.5 mm / 0.8 deg away: the fit moved.
  CHECK(translation_distance_mm(to_isometry(kNominal), to_isometry(kTrue)) > 1.4);
}

TEST_CASE("sphere solver with noise stays within its own covariance", "[calibration]") {
  const double noise = 0.02;
  const auto profiles = hemisphere(kTrue, noise, 7);
  const auto r = calibrate_scanner_sphere(profiles, options());
  CHECK(r.rms_mm == Approx(noise).epsilon(0.25));
  const double e_t = trans_err(r, kTrue), e_r = rot_err(r, kTrue);
  // The KUKA x y z sigmas include the lever arm of the rotation; 4 sigma per axis summed in
  // quadrature bounds the translation error.
  const double s_t = std::hypot(r.mount_sigma[0], r.mount_sigma[1], r.mount_sigma[2]);
  const double s_r = std::hypot(r.rotation_sigma_deg[0], r.rotation_sigma_deg[1], r.rotation_sigma_deg[2]);
  INFO(describe(r) << "errors " << e_t << " mm " << e_r << " deg");
  CHECK(e_t < 4 * s_t);
  CHECK(e_r < 4 * s_r);
  CHECK(e_t > 0);
  CHECK(r.max_mount_correlation < 0.8);
}

TEST_CASE("sphere solver converges from perturbed starts", "[calibration]") {
  const auto profiles = hemisphere(kTrue, 0, 3);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < 10; ++trial) {
    const KukaFrame start{kTrue.x_mm + 5 * u(rng), kTrue.y_mm + 5 * u(rng), kTrue.z_mm + 5 * u(rng),
                          kTrue.a_deg + 3 * u(rng), kTrue.b_deg + 3 * u(rng), kTrue.c_deg + 3 * u(rng)};
    const auto r = calibrate_scanner_sphere(profiles, options(start));
    INFO("trial " << trial);
    CHECK(trans_err(r, kTrue) < 1e-5);
    CHECK(rot_err(r, kTrue) < 1e-6);
  }
}

TEST_CASE("sphere solver refuses pose sets that do not constrain the mount", "[calibration]") {
  std::mt19937_64 rng(5);
  SECTION("too few profiles") {
    auto profiles = hemisphere(kTrue, 0, 1);
    profiles.resize(5);
    CHECK_THROWS_AS(calibrate_scanner_sphere(profiles, options()), CalibrationRefused);
  }
  SECTION("one orientation, only translated") {
    std::vector<SphereProfile> profiles;
    for (int i = 0; i < 12; ++i)
      profiles.push_back(profile_at(sensor_pose(20, 30, 10, -8.0 + 1.5 * i), kTrue, 0, rng));
    CHECK_THROWS_WITH(calibrate_scanner_sphere(profiles, options()),
                      Catch::Contains("rank-deficient") || Catch::Contains("correlate"));
  }
  SECTION("always aimed at the centre from one range") {
    std::vector<SphereProfile> profiles;
    for (const double tilt : {0.0, 25.0, 40.0})
      for (int az = 0; az < 6; ++az)
        profiles.push_back(profile_at(sensor_pose(tilt, 60.0 * az, 37.0 * az, 3.0), kTrue, 0, rng));
    CHECK_THROWS_WITH(calibrate_scanner_sphere(profiles, options()),
                      Catch::Contains("rank-deficient"));
  }
  SECTION("all rotations about one vertical axis") {
    std::vector<SphereProfile> profiles;
    for (int i = 0; i < 12; ++i)
      for (const double s : {-5.0, 0.0, 5.0})
        profiles.push_back(profile_at(sensor_pose(0, 0, 30.0 * i, s), kTrue, 0, rng));
    CHECK_THROWS_AS(calibrate_scanner_sphere(profiles, options()), CalibrationRefused);
  }
  SECTION("rotations about one axis plus a 1 degree wobble: full rank, but correlated") {
    std::vector<SphereProfile> profiles;
    for (int i = 0; i < 12; ++i)
      for (const double s : {-5.0, 0.0, 5.0})
        profiles.push_back(profile_at(sensor_pose(1.0, 90.0 * i, 30.0 * i, s, 4.0 * (i % 3 - 1),
                                                  5.0 * (i % 2)),
                                      kTrue, 0.01, rng));
    CHECK_THROWS_WITH(calibrate_scanner_sphere(profiles, options()), Catch::Contains("correlate"));
  }
  SECTION("bad input is an error, not a crash") {
    auto profiles = hemisphere(kTrue, 0, 1);
    auto o = options();
    o.sphere_radius_mm = -1;
    CHECK_THROWS_AS(calibrate_scanner_sphere(profiles, o), GeometryError);
    profiles[3].p_sensor_mm[2].x() = std::nan("");
    CHECK_THROWS_AS(calibrate_scanner_sphere(profiles, options()), GeometryError);
  }
  SECTION("wrong radius") {
    auto o = options();
    o.sphere_radius_mm = 20;
    CHECK_THROWS_AS(calibrate_scanner_sphere(hemisphere(kTrue, 0.01, 1), o), CalibrationRefused);
  }
}

TEST_CASE("held-out profiles are predicted by the fit", "[calibration]") {
  const auto all = hemisphere(kTrue, 0.02, 9);
  std::vector<SphereProfile> fit_set, held;
  for (std::size_t i = 0; i < all.size(); ++i) (i % 4 == 3 ? held : fit_set).push_back(all[i]);
  const auto r = calibrate_scanner_sphere(fit_set, options());
  const auto check = check_sphere_prediction(r, held, kRadius);
  CHECK(check.profiles == static_cast<int>(held.size()));
  CHECK(check.rms_mm < 1.5 * 0.02);
  CHECK(check.center_shift_mm < 0.05);
  // A wrong mount is visible on held-out data.
  auto wrong = r;
  wrong.T_flange_sensor = to_isometry(kNominal);
  CHECK(check_sphere_prediction(wrong, held, kRadius).rms_mm > 0.2);
}
