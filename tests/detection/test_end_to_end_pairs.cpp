// Lying pellets end to end (one mantle run shared by two pellets), on clouds from the simulator's
// scanner model through the default 250 mm/s sweep and the scan assembly, scan view given (as
// the cell does). Truth is the scene the test builds. Seed 5 of the 30-pellet demo bin ended
// with such a pair in the bin: both found at the right place but placed by a guess, never picked.
#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>

#include "core/config/config_loader.h"
#include "core/detection/model/model_detector.h"
#include "core/geometry/kuka.h"
#include "core/scan/scan_assembly.h"
#include "sim_hal/scan/simulated_scan.h"
#include "tests/detection/scene_helpers.h"

using namespace pelletcell;
using namespace pelletcell::test;

namespace {

const CellConfig& sim_cell() {
  static const CellConfig config = load_cell_config(PELLETCELL_SOURCE_DIR "/config/sim-cell.yaml");
  return config;
}

std::vector<Detection> detect_scan(const std::vector<Cylinder>& pellets) {
  const CellConfig& config = sim_cell();
  const ScanWorld world{pellets, config.bin};
  const sim::SweepPlan plan = sim::sweep_over_bin(config, 250, config.scanner.profile_rate_hz);
  const sim::SimulatedScan sim_scan = sim::simulate_scan(config, world, plan, 7);
  AssemblyOptions options = assembly_options_from_config(config);
  options.time_offset_ns = sim::calibrated_time_offset_ns(sim_scan, options.clock);
  const PointCloud cloud = assemble_scan(sim_scan.profiles, sim_scan.sweep.flange_poses, options).cloud;
  DetectionParams params = detection_params(config.bin);
  params.views = {scan_view_from_pose(plan.T_base_flange_start * to_isometry(config.scanner.T_flange_sensor),
                                      config.scanner.detector_p_sensor_mm, plan.direction_base)};
  return make_model_detector()->detect(cloud, params);
}

// One detection per truth pellet, each of the pellet's length (the detector's model) at the true
// pose and placed along its axis by the data: what the planner needs to pick it.
void check_each_placed(const std::vector<Cylinder>& truth) {
  const auto dets = detect_scan(truth);
  CHECK(dets.size() == truth.size());
  std::vector<int> used;
  for (const auto& t : truth) {
    const int k = nearest(dets, t);
    REQUIRE(k >= 0);
    CHECK(std::find(used.begin(), used.end(), k) == used.end());  // not one detection for two
    used.push_back(k);
    const Detection& d = dets[static_cast<std::size_t>(k)];
    CHECK(d.pose.length_mm == t.length_mm);
    // Within the 0.3 mm the method claims for a position from real ends, or what it claims if
    // more, and that claim within the rows' spacing (0.5 mm at 250 mm/s): a position from one
    // end of the run is as good as the last row on the pellet.
    CHECK(d.axial_position_observed);
    CHECK(d.axial_uncertainty_mm <= 0.5);
    CHECK((d.pose.center_mm - t.center_mm).norm() <= std::max(0.3, d.axial_uncertainty_mm));
    CHECK(axis_angle_deg(d.pose.axis, t.axis) < 0.5);
    // The stretch of mantle it reports as its own is on the true pellet (a cup put there seals).
    REQUIRE(d.observed_run_hi_mm > d.observed_run_lo_mm);
    for (double s : {d.observed_run_lo_mm, d.observed_run_hi_mm})
      CHECK(std::abs((d.pose.center_mm + s * d.pose.axis - t.center_mm).dot(t.axis)) <= 0.5 * t.length_mm + 0.3);
  }
}

// Two lying pellets on one line, `gap` mm between the caps, the line at `azimuth` in the bin.
std::vector<Cylinder> coaxial_pair(double azimuth, double gap) {
  const BinSpec& bin = sim_cell().bin;
  const double a = azimuth * std::numbers::pi / 180;
  const Eigen::Vector2d along(std::cos(a), std::sin(a));
  const Eigen::Vector2d p(500, 0), q = p + (16 + gap) * along;
  return {on_floor(p.x(), p.y(), 90, azimuth, bin), on_floor(q.x(), q.y(), 90, azimuth, bin)};
}

}  // namespace

TEST_CASE("end to end: two coaxial lying pellets are two pellets, each placed from its free end", "[model][sim]") {
  // Before: one mantle run of 2 L. The densest window of one length was usually right but no
  // proof (every one a guess, +-3..6 mm), and along the sweep's cross direction or touching at
  // 0.5 mm it was placed on the joint: one detection 8 mm off instead of two. Gaps of 0.05 and
  // 0.3 mm put the far end at other phases of the 0.5 mm rows than 0.5 and 1 mm do.
  for (double azimuth : {0.0, 30.0, 90.0, -45.0, 150.0}) {
    for (double gap : {0.05, 0.3, 0.5, 1.0}) {
      INFO("azimuth " << azimuth << " gap " << gap);
      check_each_placed(coaxial_pair(azimuth, gap));
    }
  }
}

TEST_CASE("end to end: offset across and at a small angle (seed 5's pair)", "[model][sim]") {
  // The pair the 30-pellet seed 5 bin left behind: end to end, 4.9 mm apart across and 5.4 deg
  // between the axes. Each one's extended cylinder meets the other's mantle 24 deg off the top,
  // inside the 35 deg band: both runs 22 mm long, both guesses, in every scan of the bin.
  const BinSpec& bin = sim_cell().bin;
  check_each_placed({on_floor(529.131, 10.498, 90, -41.6, bin), on_floor(513.134, 17.066, 90, -36.15, bin)});
  // The same offsets mirrored and along other directions.
  for (double azimuth : {0.0, 60.0, 90.0}) {
    for (double across : {-4.0, 5.0}) {
      const double a = azimuth * std::numbers::pi / 180;
      const Eigen::Vector2d along(std::cos(a), std::sin(a)), side(-std::sin(a), std::cos(a));
      const Eigen::Vector2d p(500, 0), q = p + 16.6 * along + across * side;
      INFO("azimuth " << azimuth << " across " << across);
      check_each_placed({on_floor(p.x(), p.y(), 90, azimuth, bin), on_floor(q.x(), q.y(), 90, azimuth + 5, bin)});
    }
  }
}

TEST_CASE("end to end: a lone lying pellet is not split", "[model][sim]") {
  const BinSpec& bin = sim_cell().bin;
  for (double azimuth : {0.0, 30.0, 90.0, -45.0}) {
    INFO("azimuth " << azimuth);
    check_each_placed({on_floor(500, 0, 90, azimuth, bin)});
  }
}

TEST_CASE("end to end: three in a row claim no position the data does not give", "[model][sim]") {
  // Three pellets on one line: the shared run is 3 L, the rule for two does not apply (today the
  // end ones are guesses and the middle one is missed). A detection that claims its position is
  // observed must be right.
  const BinSpec& bin = sim_cell().bin;
  for (double azimuth : {0.0, 90.0}) {
    const double a = azimuth * std::numbers::pi / 180;
    const Eigen::Vector2d along(std::cos(a), std::sin(a));
    std::vector<Cylinder> truth;
    for (int j = 0; j < 3; ++j) {
      const Eigen::Vector2d p = Eigen::Vector2d(490, -5) + j * 16.1 * along;
      truth.push_back(on_floor(p.x(), p.y(), 90, azimuth, bin));
    }
    INFO("azimuth " << azimuth);
    const auto dets = detect_scan(truth);
    REQUIRE(!dets.empty());
    for (const Detection& d : dets) {
      if (!d.axial_position_observed) continue;
      double best = 1e9;
      for (const auto& t : truth) best = std::min(best, (d.pose.center_mm - t.center_mm).norm());
      CHECK(best < 0.3);
    }
  }
}

