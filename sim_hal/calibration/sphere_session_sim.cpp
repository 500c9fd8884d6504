#include "sim_hal/calibration/sphere_session_sim.h"

#include <cmath>
#include <random>

#include "core/common/error.h"

namespace pelletcell {

namespace {

Eigen::Vector3d random_unit(std::mt19937_64& rng) {
  std::normal_distribution<double> g(0, 1);
  Eigen::Vector3d v(g(rng), g(rng), g(rng));
  while (v.norm() < 1e-6) v = Eigen::Vector3d(g(rng), g(rng), g(rng));
  return v.normalized();
}

Eigen::Isometry3d small_error(double mm, double deg, std::mt19937_64& rng) {
  Eigen::Isometry3d E = Eigen::Isometry3d::Identity();
  E.linear() = Eigen::AngleAxisd(deg_to_rad(deg), random_unit(rng)).toRotationMatrix();
  E.translation() = mm * random_unit(rng);
  return E;
}

}  // namespace

std::vector<Eigen::Isometry3d> sphere_station_poses(const SphereTarget& target,
                                                    const SphereSessionPlan& plan) {
  if (plan.azimuths < 1 || plan.tilts_deg.empty() || !(plan.standoff_mm > 0))
    throw ConfigError("sphere session: needs tilts, azimuths >= 1 and a standoff > 0");
  std::vector<Eigen::Isometry3d> out;
  int station = 0;
  for (std::size_t ring = 0; ring < plan.tilts_deg.size(); ++ring) {
    const double tilt = plan.tilts_deg[ring];
    const int n = tilt == 0 ? 1 : plan.azimuths;
    for (int k = 0; k < n; ++k, ++station) {
      // Rings are staggered in azimuth and every station turns the line differently, so the
      // rotations are about many axes.
      const double az = 360.0 * k / n + 30.0 * static_cast<double>(ring);
      const double roll = 47.0 * station;
      const Eigen::Vector3d tilt_axis(-std::sin(deg_to_rad(az)), std::cos(deg_to_rad(az)), 0);
      const Eigen::Matrix3d R =
          Eigen::AngleAxisd(deg_to_rad(tilt), tilt_axis).toRotationMatrix() *
          Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitX()).toRotationMatrix() *
          Eigen::AngleAxisd(deg_to_rad(roll), Eigen::Vector3d::UnitZ()).toRotationMatrix();
      // Deterministic spread of the aim point over the stations (golden-ratio sequences).
      const double u = std::fmod(0.618034 * station, 1.0) * 2 - 1;
      const double v = std::fmod(0.414214 * station + 0.5, 1.0) * 2 - 1;
      Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
      T.linear() = R;
      T.translation() = target.center_base_mm - R.col(2) * (plan.standoff_mm + v * plan.range_spread_mm) +
                        R.col(0) * (u * plan.lateral_spread_mm);
      out.push_back(T);
    }
  }
  return out;
}

SimulatedSphereSession simulate_sphere_session(const ScannerSpec& spec, const KukaFrame& true_mount,
                                               const SphereTarget& target,
                                               const SphereSessionPlan& plan, std::uint64_t seed) {
  if (plan.profiles_per_station < 1)
    throw ConfigError("sphere session: profiles_per_station must be >= 1");
  SimulatedSphereSession session;
  session.true_mount = true_mount;
  session.target = target;
  SphereScannerSim scanner(spec, seed);
  std::mt19937_64 rng(seed ^ 0x9e3779b97f4a7c15ULL);
  const Eigen::Isometry3d X = to_isometry(true_mount);
  const auto stations = sphere_station_poses(target, plan);
  session.stations = static_cast<int>(stations.size());
  for (std::size_t s = 0; s < stations.size(); ++s) {
    const Eigen::Isometry3d error = small_error(plan.flange_error_mm, plan.flange_error_deg, rng);
    for (int k = 0; k < plan.profiles_per_station; ++k) {
      const double y = plan.profiles_per_station == 1
                           ? 0.0
                           : -plan.sweep_half_mm + 2 * plan.sweep_half_mm * k / (plan.profiles_per_station - 1);
      Eigen::Isometry3d T_base_sensor = stations[s];
      T_base_sensor.translation() += stations[s].linear().col(1) * y;
      SphereProfile p;
      p.T_base_flange = T_base_sensor * X.inverse() * error;
      p.p_sensor_mm = profile_points_sensor(scanner.capture(target, T_base_sensor));
      session.profiles.push_back(std::move(p));
      session.station_of_profile.push_back(static_cast<int>(s));
    }
  }
  return session;
}

KukaFrame offset_mount(const KukaFrame& nominal, double offset_mm, double offset_deg,
                       std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  const Eigen::Isometry3d N = to_isometry(nominal);
  Eigen::Isometry3d T = N;
  T.linear() = N.linear() * Eigen::AngleAxisd(deg_to_rad(offset_deg), random_unit(rng)).toRotationMatrix();
  T.translation() = N.translation() + offset_mm * random_unit(rng);
  return to_kuka(T);
}

}  // namespace pelletcell
