#pragma once
// A whole simulated sphere calibration session: the robot shows the scanner (mounted with a known
// true T_flange_sensor) a sphere from a hemisphere of stations, each a short sweep of profiles
// across the sphere; the result is what the calibration gets (flange poses + profile points).
#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "core/calibration/sphere_hand_eye.h"
#include "core/config/cell_config.h"
#include "core/geometry/kuka.h"
#include "sim_hal/calibration/sphere_scan_sim.h"

namespace pelletcell {

struct SphereSessionPlan {
  std::vector<double> tilts_deg{0, 20, 35};  // view direction from the vertical, one ring each
  int azimuths = 6;                          // stations per tilted ring (the 0 ring has one)
  double standoff_mm = 240;                  // sensor origin to the sphere centre along the view
  // The aim point must move in the laser plane, else a rotation of the mount about the sphere
  // centre in that plane is invisible (the solver refuses such a set): the stations shift the
  // line along itself by up to +-lateral_spread and the range by up to +-range_spread. That
  // rotation is the weakest direction, so the spread is as wide as the fan and range allow
  // (bench/calibration: +-30 mm gives 2.4x less error than +-8 / +-15 mm).
  double lateral_spread_mm = 30;
  double range_spread_mm = 30;
  int profiles_per_station = 5;              // a short sweep along sensor y across the sphere
  double sweep_half_mm = 8;                  // -+ this about the centre
  // Robot absolute error, per station: the reported flange pose is off by a random rotation of
  // this size and a random translation of this size (0: the robot reports the truth).
  double flange_error_mm = 0;
  double flange_error_deg = 0;
};

struct SimulatedSphereSession {
  KukaFrame true_mount;
  SphereTarget target;
  std::vector<SphereProfile> profiles;     // reported flange pose + valid points per profile
  std::vector<int> station_of_profile;     // which station took each profile
  int stations = 0;
};

// T_base_sensor at the middle of each station's sweep.
std::vector<Eigen::Isometry3d> sphere_station_poses(const SphereTarget& target,
                                                    const SphereSessionPlan& plan);

// Deterministic for a seed. Profiles with no point on the sphere are kept (empty).
SimulatedSphereSession simulate_sphere_session(const ScannerSpec& spec, const KukaFrame& true_mount,
                                               const SphereTarget& target,
                                               const SphereSessionPlan& plan, std::uint64_t seed);

// `nominal` moved by exactly offset_mm (translation) and offset_deg (rotation about an axis
// through the sensor origin), in directions drawn from the seed.
KukaFrame offset_mount(const KukaFrame& nominal, double offset_mm, double offset_deg,
                       std::uint64_t seed);

}  // namespace pelletcell
