// seen_from_any: shadows of the bin walls and of taller surfaces for one sweep and for the sweep
// with the sensor turned 180 deg; the sim cell's geometry (detector 90 mm behind the laser along
// the sweep, laser origin 280 mm above the floor).
#include <catch2/catch.hpp>

#include "core/detection/common/height_grid.h"
#include "core/detection/common/scan_view.h"

using namespace pelletcell;

namespace {

BinSpec bin() {
  BinSpec b;
  b.x_min_mm = 440, b.x_max_mm = 560, b.y_min_mm = -40, b.y_max_mm = 40;
  b.floor_z_mm = 100, b.wall_height_mm = 60, b.floor_removal_mm = 0.5;
  return b;
}

ScanView view(double detector_dx) {
  ScanView v;
  v.laser_origin_mm = {500, 0, 380};
  v.sweep_direction = {1, 0, 0};
  v.detector_offset_mm = {detector_dx, 0, 0};
  return v;
}

HeightGrid grid_with_block(double x0, double x1, double z) {
  PointCloud cloud;
  for (double x = x0; x <= x1; x += 0.1)
    for (double y = -3; y <= 3; y += 0.1) cloud.points_base_mm.emplace_back(float(x), float(y), float(z));
  HeightGridParams gp;
  gp.cell_mm = 0.5;
  return HeightGrid(cloud, bin(), gp);
}

}  // namespace

TEST_CASE("scan view: the x_min wall shadows a strip on the detector's side only", "[common][scan_view]") {
  const HeightGrid grid = grid_with_block(0, 0, 0);  // no surfaces in the bin
  // From (450, 0, 112) the line to the detector (90 mm towards -x, 268 mm up) meets the wall
  // plane x = 440 at z = 112 + 268 * 10 / 90 = 142 < 160: hidden. From x = 470 it clears the top.
  CHECK_FALSE(seen_from_any(grid, bin(), {view(-90)}, {450, 0, 112}));
  CHECK(seen_from_any(grid, bin(), {view(-90)}, {470, 0, 112}));
  // Turned sensor: the detector is on the +x side, the x_min strip is lit, the x_max one is not.
  CHECK(seen_from_any(grid, bin(), {view(90)}, {450, 0, 112}));
  CHECK_FALSE(seen_from_any(grid, bin(), {view(90)}, {550, 0, 112}));
  // Two sweeps merged: both strips are seen by one of them.
  CHECK(seen_from_any(grid, bin(), {view(-90), view(90)}, {450, 0, 112}));
  CHECK(seen_from_any(grid, bin(), {view(-90), view(90)}, {550, 0, 112}));
  // Nothing known about the scan: nothing says the point was hidden.
  CHECK(seen_from_any(grid, bin(), {}, {450, 0, 112}));
}

TEST_CASE("scan view: a taller surface shadows the side away from the detector", "[common][scan_view]") {
  const HeightGrid grid = grid_with_block(478, 486, 130);
  // 4 mm beyond the block on the +x side the detector line rises 4 * 268 / 90 = 12 mm: at 124 it
  // is still below the block's top (130).
  CHECK_FALSE(seen_from_any(grid, bin(), {view(-90)}, {490, 0, 112}));
  CHECK(seen_from_any(grid, bin(), {view(-90)}, {474, 0, 112}));
  CHECK(seen_from_any(grid, bin(), {view(90)}, {490, 0, 112}));
  CHECK_FALSE(seen_from_any(grid, bin(), {view(90)}, {474, 0, 112}));
  // Beside the block, across the sweep: the detector line passes it at the side.
  CHECK(seen_from_any(grid, bin(), {view(-90)}, {490, 10, 112}));
}

TEST_CASE("scan view from the sensor pose", "[common][scan_view]") {
  Eigen::Isometry3d T_base_sensor = Eigen::Isometry3d::Identity();
  T_base_sensor.linear() = Eigen::AngleAxisd(3.14159265358979, Eigen::Vector3d::UnitX()).toRotationMatrix() *
                           Eigen::AngleAxisd(3.14159265358979 / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T_base_sensor.translation() = Eigen::Vector3d(360, 0, 380);
  const ScanView v = scan_view_from_pose(T_base_sensor, {0, 90, 0}, {2, 0, 0});
  CHECK((v.laser_origin_mm - Eigen::Vector3d(360, 0, 380)).norm() < 1e-9);
  CHECK((v.sweep_direction - Eigen::Vector3d(1, 0, 0)).norm() < 1e-12);
  CHECK((v.detector_offset_mm - Eigen::Vector3d(-90, 0, 0)).norm() < 1e-9);
}
