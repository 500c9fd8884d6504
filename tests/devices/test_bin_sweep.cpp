// The bin sweep planner against the geometry it promises (config/sim-cell.yaml): the laser line
// centre meets the floor at 90 % of the measuring range over the bin's centre line, the whole
// bin (plus margins) is crossed at constant speed, recovery passes tilt about the laser line,
// and bad input is refused with the right error.
#include <catch2/catch.hpp>

#include <cmath>

#include "core/common/error.h"
#include "core/config/config_loader.h"
#include "core/geometry/kuka.h"
#include "core/motion/bin_sweep.h"

using namespace pelletcell;

namespace {

CellConfig sim_cell() { return load_cell_config(PELLETCELL_SOURCE_DIR "/config/sim-cell.yaml"); }

// Where the sensor's z axis (the laser line centre) meets the plane z = floor.
Eigen::Vector3d line_centre_on_floor(const Eigen::Isometry3d& T_base_flange, const CellConfig& cell) {
  const Eigen::Isometry3d T_base_sensor = T_base_flange * to_isometry(cell.scanner.T_flange_sensor);
  const Eigen::Vector3d origin = T_base_sensor.translation();
  const Eigen::Vector3d view = T_base_sensor.linear().col(2);
  const double t = (cell.bin.floor_z_mm - origin.z()) / view.z();
  return origin + t * view;
}

double range_to_floor(const Eigen::Isometry3d& T_base_flange, const CellConfig& cell) {
  const Eigen::Isometry3d T_base_sensor = T_base_flange * to_isometry(cell.scanner.T_flange_sensor);
  return (line_centre_on_floor(T_base_flange, cell) - T_base_sensor.translation()).norm();
}

}  // namespace

TEST_CASE("pass 0 looks straight down and crosses the whole bin along x at the scan speed") {
  const CellConfig cell = sim_cell();
  const CartesianLimits limits = CartesianLimits::from(cell.robot);
  const BinSweep sweep = plan_bin_sweep(cell, 0, limits);
  CHECK(sweep.tilt_deg == 0);
  CHECK(sweep.speed_mm_s == cell.picking.scan_speed_mm_s);

  const Eigen::Isometry3d T_base_sensor = sweep.T_base_flange_from * to_isometry(cell.scanner.T_flange_sensor);
  CHECK(T_base_sensor.linear().col(2).z() == Approx(-1).margin(1e-12));  // looking down
  // The sim-cell mount turns the sensor so that the line (sensor x) spans y: the sweep runs along x.
  CHECK(std::abs(T_base_sensor.linear().col(0).y()) == Approx(1).margin(1e-12));

  const double floor_range = cell.scanner.z_min_mm + 0.9 * (cell.scanner.z_max_mm - cell.scanner.z_min_mm);
  const Eigen::Vector3d from = line_centre_on_floor(sweep.T_base_flange_from, cell);
  const Eigen::Vector3d to = line_centre_on_floor(sweep.T_base_flange_to, cell);
  CHECK(range_to_floor(sweep.T_base_flange_from, cell) == Approx(floor_range));
  CHECK(from.x() == Approx(cell.bin.x_min_mm - 10));
  CHECK(to.x() == Approx(cell.bin.x_max_mm + 10));
  CHECK(from.y() == Approx(0.5 * (cell.bin.y_min_mm + cell.bin.y_max_mm)).margin(1e-9));
  CHECK(to.y() == Approx(from.y()).margin(1e-9));

  // Constant speed between from and to; the run-up starts before from on the same line.
  const auto [t_from, t_to] = sweep.trajectory.constant_speed_window_s();
  CHECK(sweep.trajectory.speed_at(0.5 * (t_from + t_to)) == Approx(cell.picking.scan_speed_mm_s));
  CHECK(translation_distance_mm(sweep.trajectory.pose_at(t_from), sweep.T_base_flange_from) < 1e-6);
  CHECK(translation_distance_mm(sweep.trajectory.pose_at(t_to), sweep.T_base_flange_to) < 1e-6);
  CHECK(sweep.trajectory.start_pose().translation().x() < sweep.T_base_flange_from.translation().x());
  CHECK(rotation_distance_deg(sweep.trajectory.start_pose(), sweep.T_base_flange_from) < 1e-9);
}

TEST_CASE("recovery passes tilt the sensor about its laser line, alternating") {
  const CellConfig cell = sim_cell();
  const CartesianLimits limits = CartesianLimits::from(cell.robot);
  const BinSweep down = plan_bin_sweep(cell, 0, limits);
  const BinSweep plus = plan_bin_sweep(cell, 1, limits);
  const BinSweep minus = plan_bin_sweep(cell, 2, limits);
  CHECK(plus.tilt_deg == kRecoveryTiltDeg);
  CHECK(minus.tilt_deg == -kRecoveryTiltDeg);
  CHECK(plan_bin_sweep(cell, 3, limits).tilt_deg == kRecoveryTiltDeg);
  CHECK(rotation_distance_deg(plus.T_base_flange_from, down.T_base_flange_from) == Approx(kRecoveryTiltDeg));

  const Eigen::Matrix3d mount = to_isometry(cell.scanner.T_flange_sensor).linear();
  const Eigen::Matrix3d R_down = down.T_base_flange_from.linear() * mount;
  const Eigen::Matrix3d R_plus = plus.T_base_flange_from.linear() * mount;
  CHECK((R_plus.col(0) - R_down.col(0)).norm() < 1e-9);  // same laser line direction
  const double floor_range = cell.scanner.z_min_mm + 0.9 * (cell.scanner.z_max_mm - cell.scanner.z_min_mm);
  CHECK(range_to_floor(plus.T_base_flange_from, cell) == Approx(floor_range));
  // The margin grows by the lean of the tilted line over the wall height.
  const double lean = cell.bin.wall_height_mm * std::tan(deg_to_rad(kRecoveryTiltDeg));
  CHECK(line_centre_on_floor(plus.T_base_flange_from, cell).x() == Approx(cell.bin.x_min_mm - 10 - lean));
  CHECK(line_centre_on_floor(minus.T_base_flange_to, cell).x() == Approx(cell.bin.x_max_mm + 10 + lean));
  CHECK(plus.variant != down.variant);
}

TEST_CASE("bad input is refused with the error that names it") {
  const CellConfig cell = sim_cell();
  const CartesianLimits limits = CartesianLimits::from(cell.robot);
  CHECK_THROWS_AS(plan_bin_sweep(cell, -1, limits), ConfigError);

  CellConfig fast = cell;
  fast.picking.scan_speed_mm_s = cell.robot.max_speed_mm_s * 2;
  CHECK_THROWS_AS(plan_bin_sweep(fast, 0, limits), LimitError);

  CellConfig still = cell;
  still.picking.scan_speed_mm_s = 0;
  CHECK_THROWS_AS(plan_bin_sweep(still, 0, limits), ConfigError);

  CellConfig no_bin = cell;
  no_bin.bin.x_max_mm = no_bin.bin.x_min_mm;
  CHECK_THROWS_AS(plan_bin_sweep(no_bin, 0, limits), ConfigError);

  CellConfig no_range = cell;
  no_range.scanner.z_max_mm = no_range.scanner.z_min_mm;
  CHECK_THROWS_AS(plan_bin_sweep(no_range, 0, limits), ConfigError);

  CellConfig looking_up = cell;
  looking_up.scanner.T_flange_sensor.b_deg = 180;
  CHECK_THROWS_AS(plan_bin_sweep(looking_up, 0, limits), ConfigError);

  CellConfig narrow = cell;  // the run-out would leave the workspace
  narrow.robot.workspace.x_max_mm = cell.bin.x_max_mm + 15;
  CHECK_THROWS_AS(plan_bin_sweep(narrow, 0, CartesianLimits::from(narrow.robot)), LimitError);
}
