// Scan passes and floor coverage against the sim cell's geometry, derived here from the config:
// the detector rides detector_p_sensor (90 mm) on the -x side of the laser, the line meets the
// floor 280 mm below the sensor (90 % of the 190..290 range), so straight down a 60 mm wall
// shadows the detector over (wall - h) x 90 / (280 - h) beside x_min; a 15 deg tilt shadows the
// laser over (wall - h) x tan 15 beside the wall it leans away from.
#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>

#include "core/cell/scan_views.h"
#include "world_devices.h"

using namespace pelletcell;
using namespace pelletcell::cell;
using namespace pelletcell::cell::testing;

namespace {

double max_x(const FloorCoverage& c) {
  double m = -1e9;
  for (const auto& p : c.unseen) m = std::max(m, p.x());
  return m;
}
double min_x(const FloorCoverage& c) {
  double m = 1e9;
  for (const auto& p : c.unseen) m = std::min(m, p.x());
  return m;
}

}  // namespace

TEST_CASE("floor coverage: each view leaves a wall strip, straight down plus tilted -15 leaves none", "[cell][scan_views]") {
  const CellConfig config = sim_cell_config();
  const BinSpec& bin = config.bin;
  const double h = 0.5 * config.pellet.diameter_mm;  // the sample height above the floor
  const double range_to_floor = config.scanner.z_min_mm + 0.9 * (config.scanner.z_max_mm - config.scanner.z_min_mm);
  const double detector_mm = config.scanner.detector_p_sensor_mm.norm();
  const double straight_strip = (bin.wall_height_mm - h) * detector_mm / (range_to_floor - h);
  const double tilted_laser_strip = (bin.wall_height_mm - h) * std::tan(15.0 * 3.14159265358979 / 180);

  const FloorCoverage straight = floor_coverage(config, {0});
  REQUIRE(straight.samples > 1000);
  REQUIRE_FALSE(straight.unseen.empty());
  CHECK(max_x(straight) <= bin.x_min_mm + straight_strip + 0.01);
  CHECK(max_x(straight) >= bin.x_min_mm + straight_strip - 2.0);  // 2 mm sample grid
  // The whole strip, every y: (strip - inset) / 2 columns x the rows.
  const int rows = static_cast<int>(std::floor((bin.y_max_mm - bin.y_min_mm - 2 * h) / 2.0)) + 1;
  CHECK(static_cast<int>(straight.unseen.size()) % rows == 0);

  const FloorCoverage ahead = floor_coverage(config, {2});
  REQUIRE_FALSE(ahead.unseen.empty());
  CHECK(min_x(ahead) >= bin.x_max_mm - tilted_laser_strip - 0.01);
  CHECK(min_x(ahead) <= bin.x_max_mm - tilted_laser_strip + 2.0);

  const FloorCoverage back = floor_coverage(config, {1});
  CHECK(max_x(back) > max_x(straight));  // the detector looks further back: a wider x_min strip

  CHECK(floor_coverage(config, {0, 2}).complete());
  CHECK(floor_coverage(config, {1, 2}).complete());
  CHECK_FALSE(floor_coverage(config, {0, 1}).complete());  // both leave the x_min side dark
}

TEST_CASE("recovery views are the passes the normal scan does not use, each once", "[cell][scan_views]") {
  CHECK(next_recovery_passes({0}, {}) == std::vector<int>{1});
  CHECK(next_recovery_passes({0}, {1}) == std::vector<int>{2});
  CHECK(next_recovery_passes({0}, {1, 2}).empty());
  CHECK(next_recovery_passes({0, 2}, {}) == std::vector<int>{1});
  CHECK(next_recovery_passes({0, 2}, {1}).empty());
  CHECK(next_recovery_passes({1, 2}, {}) == std::vector<int>{0});
}

TEST_CASE("a scan of several passes merges clouds, views and report counts", "[cell][scan_views]") {
  ScanData a, b;
  a.cloud.points_base_mm = {Eigen::Vector3f(1, 2, 3)};
  b.cloud.points_base_mm = {Eigen::Vector3f(4, 5, 6), Eigen::Vector3f(7, 8, 9)};
  a.views.resize(1);
  a.report.profiles_in = 10;
  a.report.points_out = 1;
  b.report.profiles_in = 5;
  b.report.points_out = 2;
  append_scan(a, std::move(b));
  CHECK(a.cloud.points_base_mm.size() == 3);
  CHECK(a.cloud.points_base_mm[2] == Eigen::Vector3f(7, 8, 9));
  CHECK(a.views.size() == 1);
  CHECK(a.report.profiles_in == 15);
  CHECK(a.report.points_out == 3);

  const CellConfig config = sim_cell_config();
  WorldCellDevices devices(config, small_pile(config, 3, 5), 11);
  const ScanData merged = scan_passes(devices, {0, 2});
  CHECK(devices.scans == 2);
  CHECK(merged.views.size() == 1);  // only the untilted sweep is a view detection models
  const ScanData straight = devices.scan_bin(0);
  const ScanData tilted = devices.scan_bin(2);
  CHECK(merged.cloud.size() == straight.cloud.size() + tilted.cloud.size());
}
