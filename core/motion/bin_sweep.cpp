#include "core/motion/bin_sweep.h"

#include <cmath>
#include <string>

#include "core/common/error.h"
#include "core/geometry/kuka.h"

namespace pelletcell {
namespace {

constexpr double kCoverageMarginMm = 10.0;
constexpr double kFloorAtRangeFraction = 0.9;

double tilt_of_pass(int pass) {
  if (pass == 0) return 0.0;
  return (pass % 2 == 1) ? kRecoveryTiltDeg : -kRecoveryTiltDeg;
}

std::string variant_of(double tilt_deg) {
  if (tilt_deg == 0) return "straight down";
  return std::string("tilted ") + (tilt_deg > 0 ? "+" : "-") + std::to_string(static_cast<int>(std::abs(tilt_deg))) +
         " deg about the laser line";
}

}  // namespace

BinSweep plan_bin_sweep(const CellConfig& config, int pass, const CartesianLimits& limits, bool reverse) {
  const ScannerSpec& scanner = config.scanner;
  const BinSpec& bin = config.bin;
  if (pass < 0) throw ConfigError("bin sweep: pass " + std::to_string(pass) + " must be >= 0");
  if (!(scanner.z_max_mm > scanner.z_min_mm)) throw ConfigError("bin sweep: scanner.z_min..z_max is empty");
  if (!(bin.x_max_mm > bin.x_min_mm) || !(bin.y_max_mm > bin.y_min_mm)) throw ConfigError("bin sweep: the bin box is empty");
  const double speed_mm_s = config.picking.scan_speed_mm_s;
  if (!(speed_mm_s > 0)) throw ConfigError("bin sweep: picking.scan_speed_mm_s must be > 0");

  BinSweep sweep;
  sweep.pass = pass;
  sweep.tilt_deg = tilt_of_pass(pass);
  sweep.variant = variant_of(sweep.tilt_deg);
  sweep.speed_mm_s = speed_mm_s;

  // The sensor orientation first (straight-down flange, then the tilt about the sensor's own x),
  // the flange follows from the mount, so any T_flange_sensor gives the same view.
  const Eigen::Isometry3d T_flange_sensor = to_isometry(scanner.T_flange_sensor);
  const Eigen::Matrix3d R_base_sensor_down = kuka_rotation(0, 0, 180) * T_flange_sensor.linear();
  const Eigen::Matrix3d R_base_sensor =
      R_base_sensor_down * Eigen::AngleAxisd(deg_to_rad(sweep.tilt_deg), Eigen::Vector3d::UnitX()).toRotationMatrix();
  const Eigen::Vector3d view_axis = R_base_sensor.col(2);
  if (view_axis.z() > -0.5) throw ConfigError("bin sweep: with the flange at C = 180 the scanner mount does not look down");

  const Eigen::Vector3d scan_axis_sensor_y = R_base_sensor_down.col(1);
  const bool along_x = std::abs(scan_axis_sensor_y.x()) >= std::abs(scan_axis_sensor_y.y());
  const int along = along_x ? 0 : 1, across = along_x ? 1 : 0;
  const double along_min = along_x ? bin.x_min_mm : bin.y_min_mm;
  const double along_max = along_x ? bin.x_max_mm : bin.y_max_mm;
  const double cross_centre = along_x ? 0.5 * (bin.y_min_mm + bin.y_max_mm) : 0.5 * (bin.x_min_mm + bin.x_max_mm);
  // A tilted line meets a pile top (up to the wall height) displaced from where it meets the floor.
  const double lean_mm = bin.wall_height_mm * std::tan(deg_to_rad(std::abs(sweep.tilt_deg)));
  const double margin_mm = kCoverageMarginMm + lean_mm;
  const double floor_range_mm = scanner.z_min_mm + kFloorAtRangeFraction * (scanner.z_max_mm - scanner.z_min_mm);

  const auto flange_at = [&](double along_mm) {
    Eigen::Vector3d line_on_floor(0, 0, bin.floor_z_mm);
    line_on_floor[along] = along_mm;
    line_on_floor[across] = cross_centre;
    Eigen::Isometry3d T_base_sensor = Eigen::Isometry3d::Identity();
    T_base_sensor.linear() = R_base_sensor;
    T_base_sensor.translation() = line_on_floor - view_axis * floor_range_mm;
    return Eigen::Isometry3d(T_base_sensor * T_flange_sensor.inverse());
  };
  sweep.reverse = reverse;
  sweep.T_base_flange_from = flange_at(reverse ? along_max + margin_mm : along_min - margin_mm);
  sweep.T_base_flange_to = flange_at(reverse ? along_min - margin_mm : along_max + margin_mm);
  sweep.trajectory = CartesianTrajectory::sweep(sweep.T_base_flange_from, sweep.T_base_flange_to, speed_mm_s, limits);
  return sweep;
}

}  // namespace pelletcell
