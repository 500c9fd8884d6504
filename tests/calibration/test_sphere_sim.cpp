// The simulated calibration sphere: the laser fan of the scanner model cast at a sphere must give
// points on that sphere (to the raw quantisation), where the geometry says, and none where the
// sensor cannot see.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

#include "core/common/error.h"
#include "core/geometry/kuka.h"
#include "sim_hal/calibration/sphere_scan_sim.h"
#include "sim_hal/scanner/laser_scanner_model.h"

using namespace pelletcell;

namespace {

Eigen::Isometry3d looking_down(double x, double y, double z) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitX()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(x, y, z);
  return T;
}

}  // namespace

TEST_CASE("sphere scan: noiseless points lie on the sphere", "[calibration][sim]") {
  const ScannerSpec spec = scancontrol_29xx_100_spec();
  SphereScannerSim sim(spec, 1, true);
  const SphereTarget target;  // centre (500, 0, 150), r 12.7, floor 0
  const Eigen::Isometry3d T = looking_down(500, 0, 150 + 240);
  const auto pts = profile_points_sensor(sim.capture(target, T));
  REQUIRE(pts.size() > 100);
  double max_err = 0, min_z = 1e9, max_x = 0;
  for (const auto& p : pts) {
    max_err = std::max(max_err, std::abs((T * p - target.center_base_mm).norm() - target.radius_mm));
    min_z = std::min(min_z, p.z());
    max_x = std::max(max_x, std::abs(p.x()));
  }
  CHECK(max_err < 0.01);                     // raw steps are 0.005 mm in x and z
  CHECK(min_z == Approx(240 - 12.7).margin(0.005));  // the top of the sphere
  // The lit arc ends where the incidence reaches 80 deg, not at the silhouette.
  CHECK(max_x < 12.7);
  CHECK(max_x > 12.7 * std::sin(deg_to_rad(60)));
  // Nothing but the sphere: the floor is 390 mm away, beyond z_max 290.
  for (const auto& p : pts) CHECK((T * p).z() > 150);
}

TEST_CASE("sphere scan: off the sphere, out of range and floor shadow", "[calibration][sim]") {
  const ScannerSpec spec = scancontrol_29xx_100_spec();
  SphereScannerSim sim(spec, 1, true);
  SphereTarget target;
  // The laser plane 13 mm beside the centre misses a 12.7 mm sphere.
  CHECK(profile_points_sensor(sim.capture(target, looking_down(500, 13, 390))).empty());
  // Too far: the sphere top is at 337 mm > z_max.
  CHECK(profile_points_sensor(sim.capture(target, looking_down(500, 0, 500))).empty());
  // A floor in range (260 mm): points on the floor on both sides of the sphere, none of them
  // hidden from the detector by the sphere.
  target.floor_z_mm = 150 - 12.7 - 20;
  const Eigen::Isometry3d T = looking_down(500, 0, 150 + 12.7 + 215);
  const Eigen::Vector3d detector = T * spec.detector_p_sensor_mm;
  const auto pts = profile_points_sensor(sim.capture(target, T));
  int on_floor = 0, on_sphere = 0;
  for (const auto& p : pts) {
    const Eigen::Vector3d q = T * p;
    if (std::abs(q.z() - target.floor_z_mm) < 0.01) {
      ++on_floor;
      // Segment to the detector clear of the sphere: closest approach of the line > radius.
      const Eigen::Vector3d d = (detector - q).normalized();
      const Eigen::Vector3d w = target.center_base_mm - q;
      const double t = std::clamp(w.dot(d), 0.0, (detector - q).norm());
      CHECK((q + t * d - target.center_base_mm).norm() > target.radius_mm);
    }
    else if (std::abs((q - target.center_base_mm).norm() - target.radius_mm) < 0.01) ++on_sphere;
    else FAIL("a point on neither surface: " << q.transpose());
  }
  CHECK(on_floor > 100);
  CHECK(on_sphere > 100);
}

TEST_CASE("sphere scan: noise and bad input", "[calibration][sim]") {
  ScannerSpec spec = scancontrol_29xx_100_spec();
  spec.noise_sigma_mm = 0.05;
  spec.outlier_probability = 0;
  SphereScannerSim sim(spec, 4);
  SphereScannerSim truth(spec, 4, true);
  const SphereTarget target;
  const Eigen::Isometry3d T = looking_down(500, 0, 390);
  const Profile exact = truth.capture(target, T);
  double sum2 = 0;
  int n = 0;
  for (int k = 0; k < 20; ++k) {
    const Profile noisy = sim.capture(target, T);
    for (std::size_t i = 0; i < noisy.size(); ++i) {
      if (!noisy.valid(i) || !exact.valid(i)) continue;
      // Noise is along the ray: the range differs, the ray (x/z ratio) does not.
      const Eigen::Vector2d a(noisy.scaling.x_mm(noisy.x_raw[i]), noisy.scaling.z_mm(noisy.z_raw[i]));
      const Eigen::Vector2d b(exact.scaling.x_mm(exact.x_raw[i]), exact.scaling.z_mm(exact.z_raw[i]));
      const double dr = a.norm() - b.norm();
      sum2 += dr * dr;
      ++n;
    }
  }
  REQUIRE(n > 1000);
  CHECK(std::sqrt(sum2 / n) == Approx(0.05).epsilon(0.1));
  CHECK_THROWS_AS(sim.capture(SphereTarget{{0, 0, 0}, -1, 0}, T), GeometryError);
  Eigen::Isometry3d bad = T;
  bad.translation().x() = std::nan("");
  CHECK_THROWS_AS(sim.capture(target, bad), GeometryError);
  spec.z_max_mm = 100;  // below z_min
  CHECK_THROWS_AS(SphereScannerSim(spec, 1), ConfigError);
}
