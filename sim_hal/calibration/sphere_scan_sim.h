#pragma once
// A calibration sphere in the simulated scanner's world. The scanner model (sim_hal/scanner) knows
// only pellets and the bin; this casts the same laser fan (the model's ray angles, measuring
// range, incidence limits, noise, outliers and raw u16 quantisation) at a sphere standing on a
// floor plane, and returns the Profile the sensor would send.
#include <Eigen/Geometry>
#include <cstdint>
#include <random>
#include <vector>

#include "core/config/cell_config.h"
#include "core/scan/profile.h"

namespace pelletcell {

struct SphereTarget {
  Eigen::Vector3d center_base_mm{500, 0, 150};
  double radius_mm = 12.7;   // a 1 inch calibration sphere
  double floor_z_mm = 0;     // the table under the sphere's post (base frame)
};

class SphereScannerSim {
 public:
  // Throws ConfigError for a spec the scanner model refuses.
  SphereScannerSim(const ScannerSpec& spec, std::uint64_t seed, bool noiseless = false,
                   double outlier_min_mm = 2.0, double outlier_max_mm = 8.0);

  // Throws GeometryError for a non-finite pose or a target with radius <= 0.
  Profile capture(const SphereTarget& target, const Eigen::Isometry3d& T_base_sensor);

  const ScannerSpec& spec() const { return spec_; }

 private:
  ScannerSpec spec_;
  bool noiseless_;
  double outlier_min_mm_, outlier_max_mm_;
  std::vector<Eigen::Vector3d> ray_dirs_sensor_;
  std::mt19937_64 rng_;
};

// The valid points of a profile in mm, sensor frame (y = 0).
std::vector<Eigen::Vector3d> profile_points_sensor(const Profile& profile);

}  // namespace pelletcell
