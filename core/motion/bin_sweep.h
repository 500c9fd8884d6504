#pragma once
// The scanning sweep over the configured bin as a CartesianTrajectory of FLANGE poses (RSI runs
// in tool 0), at picking.scan_speed_mm_s. Pure planning: no I/O, no clock.
//
// Passes (each a view with other shadows; picking.scan_passes says which make one scan, the
// controller merges them and uses the others as recovery views, core/cell/scan_views.h):
//   pass 0: sensor straight down (flange A 0, B 0, C 180), the laser line across the bin.
//   pass 1: the sensor tilted by +kRecoveryTiltDeg about its laser line (looks back along the sweep).
//   pass 2: tilted by -kRecoveryTiltDeg (looks ahead).
//   pass >= 3: pass 1 and 2 alternate.
// A 180 deg turn of the sensor about its z is not offered: it is beyond robot.max_correction_angle
// (100 deg in config/sim-cell.yaml) from the RSI start pose.
// Every pass: sweep along the base axis (x or y) nearest the sensor's y axis, the line centre over
// the bin's centre line, the line centre meeting the bin floor at 90 % of the measuring range,
// at constant speed from 10 mm (plus the tilt's lean over the wall height) before the bin to the
// same beyond it; the trajectory runs up before and out after that (start there first).
#include <Eigen/Geometry>
#include <string>

#include "core/config/cell_config.h"
#include "core/motion/limits.h"
#include "core/motion/trajectory.h"

namespace pelletcell {

inline constexpr double kRecoveryTiltDeg = 15.0;

struct BinSweep {
  int pass = 0;
  double tilt_deg = 0;  // about the sensor x axis (the laser line)
  std::string variant;  // "straight down", "tilted +15 deg about the laser line", ...
  Eigen::Isometry3d T_base_flange_from = Eigen::Isometry3d::Identity();  // constant speed from here
  Eigen::Isometry3d T_base_flange_to = Eigen::Isometry3d::Identity();    // ... to here
  double speed_mm_s = 0;
  bool reverse = false;  // from the far end of the bin back
  CartesianTrajectory trajectory;  // run-up + constant speed + run-out; starts at start_pose()
};

// Throws ConfigError (no measuring range, empty bin, a mount that does not look down, pass < 0)
// and LimitError (speed above the limits, run-up or run-out outside the workspace).
// reverse: the same line the other way (a timing calibration compares both directions).
BinSweep plan_bin_sweep(const CellConfig& config, int pass, const CartesianLimits& limits, bool reverse = false);

}  // namespace pelletcell
