// The model method on clouds made by the simulator's scanner model (laser and detector shadows,
// grazing dropout, noise, quantisation) through the default sweep and the real scan assembly, in
// the sim cell's bin: the cases the physics-pile evaluation showed (bench/detection_eval).
#include <catch2/catch.hpp>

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

PointCloud scan(const std::vector<Cylinder>& pellets, double speed_mm_s) {
  const CellConfig& config = sim_cell();
  const ScanWorld world{pellets, config.bin};
  const sim::SimulatedScan sim_scan = sim::simulate_scan(
      config, world, sim::sweep_over_bin(config, speed_mm_s, config.scanner.profile_rate_hz), 7);
  AssemblyOptions options = assembly_options_from_config(config);
  options.time_offset_ns = sim::calibrated_time_offset_ns(sim_scan, options.clock);
  return assemble_scan(sim_scan.profiles, sim_scan.sweep.flange_poses, options).cloud;
}

// Largest centre error over the truth pellets; every one must be found (within 2 mm, 5 deg).
double worst_centre_error(const std::vector<Cylinder>& truth, double speed_mm_s, double diameter = 12,
                          double length = 16) {
  const auto dets = make_model_detector()->detect(scan(truth, speed_mm_s),
                                                  detection_params(sim_cell().bin, diameter, length));
  double worst = 0;
  for (const auto& t : truth) {
    const int k = nearest(dets, t);
    REQUIRE(k >= 0);
    const double e = (dets[static_cast<std::size_t>(k)].pose.center_mm - t.center_mm).norm();
    REQUIRE(e < 2.0);
    CHECK(axis_angle_deg(dets[static_cast<std::size_t>(k)].pose.axis, t.axis) < 1.0);
    worst = std::max(worst, e);
  }
  return worst;
}

}  // namespace

TEST_CASE("model on scanner-model clouds: a lone lying pellet along the sweep", "[model][sim]") {
  const BinSpec& bin = sim_cell().bin;
  CHECK(worst_centre_error({on_floor(500, 0, 90, 0, bin)}, 100) < 0.1);
  CHECK(worst_centre_error({on_floor(500, 0, 90, 0, bin)}, 250) < 0.1);
}

TEST_CASE("model on scanner-model clouds: a lone lying pellet across the sweep", "[model][sim]") {
  const BinSpec& bin = sim_cell().bin;
  CHECK(worst_centre_error({on_floor(500, 0, 90, 90, bin)}, 100) < 0.1);
  CHECK(worst_centre_error({on_floor(500, 0, 90, 35, bin)}, 100) < 0.1);
}

TEST_CASE("model on scanner-model clouds: small standing pellets at the default 250 mm/s sweep", "[model][sim]") {
  // 0.5 mm between profiles, cells of 0.33 mm for 8 mm pellets: every third column was empty and
  // no cap was found before the grid adapted its cells to the row spacing.
  const BinSpec& bin = sim_cell().bin;
  const std::vector<Cylinder> truth = {on_floor(470, -15, 0, 0, bin, 8, 10), on_floor(500, 10, 0, 0, bin, 8, 10),
                                       on_floor(530, -5, 0, 0, bin, 8, 10), on_floor(505, -20, 90, 30, bin, 8, 10)};
  CHECK(worst_centre_error(truth, 250, 8, 10) < 0.1);
}

TEST_CASE("model on scanner-model clouds: two lying pellets end to end, touching", "[model][sim]") {
  const BinSpec& bin = sim_cell().bin;
  CHECK(worst_centre_error({on_floor(484, 0, 90, 0, bin), on_floor(500.05, 0, 90, 0, bin)}, 100) < 0.15);
  CHECK(worst_centre_error({on_floor(500, -8, 90, 90, bin), on_floor(500, 8.05, 90, 90, bin)}, 100) < 0.15);
}

TEST_CASE("model on scanner-model clouds: a lying pellet in the shadow of a standing one", "[model][sim]") {
  // The standing pellet (16 mm tall) shadows the end of the lying one (12 mm) on one side of the
  // sweep: the mantle run stops short of that end, and the position must come from the free end.
  const BinSpec& bin = sim_cell().bin;
  for (double side : {-1.0, 1.0}) {
    CHECK(worst_centre_error({on_floor(500, 0, 90, 0, bin), on_floor(500 + side * 17, 0, 0, 0, bin)}, 100) < 0.15);
  }
}

TEST_CASE("model on scanner-model clouds: a lying pellet whose end is in the bin wall's shadow", "[model][sim]") {
  // Near the x walls the 60 mm wall hides the floor and the pellet end closest to it from the
  // detector; only the far end (with nothing beyond it) places the pellet along its axis.
  const BinSpec& bin = sim_cell().bin;
  CHECK(worst_centre_error({on_floor(bin.x_min_mm + 15, 0, 90, 0, bin)}, 100) < 0.1);
  CHECK(worst_centre_error({on_floor(bin.x_max_mm - 15, 0, 90, 0, bin)}, 100) < 0.1);
}

TEST_CASE("model on scanner-model clouds: small lying pellets in a V share one smooth patch", "[model][sim]") {
  // From a physics pile (seed 20, 8x10): the two mantles meet at a shallow crease and grow into
  // one patch that is no single cylinder; both were missed before pieces of it were proposed.
  const BinSpec& bin = sim_cell().bin;
  const std::vector<Cylinder> truth = {on_floor(525.6, 16.8, 90, -23.5, bin, 8, 10),
                                       on_floor(537.7, 16.1, 90, 19.3, bin, 8, 10)};
  CHECK(worst_centre_error(truth, 250, 8, 10) < 0.15);
}

TEST_CASE("model on scanner-model clouds: a lying pellet in the wall shadow against a standing one", "[model][sim]") {
  // The lying pellet's x_min end is in the wall's detector shadow and its other end abuts a
  // standing pellet whose cap is higher than the mantle: no end proves where it is. Placed from
  // the shadow's edge it overlapped the standing pellet, which was then dropped; the standing
  // pellet bounds it instead, and it is flagged as not placed by the data.
  const BinSpec& bin = sim_cell().bin;
  const Cylinder standing = on_floor(bin.x_min_mm + 27.3, 0, 0, 0, bin);
  const Cylinder lying = on_floor(bin.x_min_mm + 13.2, 0, 90, 0, bin);
  const auto dets = make_model_detector()->detect(scan({standing, lying}, 250), detection_params(bin));
  const int s = nearest(dets, standing), l = nearest(dets, lying);
  REQUIRE(s >= 0);
  REQUIRE(l >= 0);
  REQUIRE(s != l);
  CHECK((dets[static_cast<std::size_t>(s)].pose.center_mm - standing.center_mm).norm() < 0.1);
  CHECK(dets[static_cast<std::size_t>(s)].axial_position_observed);
  CHECK((dets[static_cast<std::size_t>(l)].pose.center_mm - lying.center_mm).norm() < 0.5);
  CHECK_FALSE(dets[static_cast<std::size_t>(l)].axial_position_observed);
  CHECK(dets[static_cast<std::size_t>(l)].axial_uncertainty_mm > 0.5);
  // The mantle stretch it reports as seen is on the true pellet, end to end (a cup put there seals).
  const Detection& d = dets[static_cast<std::size_t>(l)];
  REQUIRE(d.observed_run_hi_mm > d.observed_run_lo_mm);
  for (double t : {d.observed_run_lo_mm, d.observed_run_hi_mm}) {
    const double along_truth = (d.pose.center_mm + t * d.pose.axis - lying.center_mm).dot(lying.axis);
    CHECK(std::abs(along_truth) <= 0.5 * lying.length_mm + 0.3);
  }
}

TEST_CASE("model on scanner-model clouds: the scan view tells a wall shadow from a free end", "[model][sim]") {
  // A lying pellet whose x_min end is in the wall's detector shadow; beyond its other end, 4 mm
  // away, stands a taller pellet. Without the view that taller neighbour might shadow the end,
  // so neither end proves anything and the pellet is flagged as placed by a guess. With the view
  // (the detector looks from the x_min side, so the standing pellet shadows only its own far
  // side) the free end places it.
  const CellConfig& config = sim_cell();
  const BinSpec& bin = config.bin;
  const Cylinder lying = on_floor(bin.x_min_mm + 21, 0, 90, 0, bin);
  const Cylinder standing = on_floor(bin.x_min_mm + 39, 0, 0, 0, bin);
  const PointCloud cloud = scan({lying, standing}, 250);
  const sim::SweepPlan plan = sim::sweep_over_bin(config, 250, config.scanner.profile_rate_hz);
  DetectionParams with_view = detection_params(bin);
  with_view.views = {scan_view_from_pose(plan.T_base_flange_start * to_isometry(config.scanner.T_flange_sensor),
                                         config.scanner.detector_p_sensor_mm, plan.direction_base)};
  for (bool view_known : {false, true}) {
    const auto dets = make_model_detector()->detect(cloud, view_known ? with_view : detection_params(bin));
    const int l = nearest(dets, lying), s = nearest(dets, standing);
    REQUIRE(l >= 0);
    REQUIRE(s >= 0);
    CHECK((dets[static_cast<std::size_t>(s)].pose.center_mm - standing.center_mm).norm() < 0.1);
    const Detection& d = dets[static_cast<std::size_t>(l)];
    CHECK(d.axial_position_observed == view_known);
    if (view_known) CHECK((d.pose.center_mm - lying.center_mm).norm() < 0.15);
  }
}

TEST_CASE("model on scanner-model clouds: a mantle run longer than a pellet, one end in the wall's shadow",
          "[model][sim]") {
  // Two lying pellets end to end along one line, the far end of the pair in the x_min wall's
  // detector shadow: the shared run's ends are not both free, so where one pellet ends is not in
  // the data (pairs with both ends free: test_end_to_end_pairs.cpp). The pellet outside the
  // shadow is found; it may be a guess, but a position claimed as observed must be right and a
  // stretch claimed as its own must lie on it.
  const BinSpec& bin = sim_cell().bin;
  for (double x : {452.0, 456.0}) {
    INFO("x " << x);
    const Cylinder shadowed = on_floor(x, 0, 90, 0, bin), outside = on_floor(x + 16.05, 0, 90, 0, bin);
    const auto dets = make_model_detector()->detect(scan({shadowed, outside}, 250), detection_params(bin));
    const int k = nearest(dets, outside);
    REQUIRE(k >= 0);
    const Detection& d = dets[static_cast<std::size_t>(k)];
    CHECK((d.pose.center_mm - outside.center_mm).norm() < 0.15);
    if (d.axial_position_observed) CHECK((d.pose.center_mm - outside.center_mm).norm() < 0.3);
    for (double t : {d.observed_run_lo_mm, d.observed_run_hi_mm})
      CHECK(std::abs((d.pose.center_mm + t * d.pose.axis - outside.center_mm).dot(outside.axis)) <= 8.3);
  }
}

namespace {

// Every truth pellet found and placed along its axis by the data, within the 0.3 mm the method
// claims for a position from a real end or a whole run (the planner allows 1 mm).
void check_placed_by_data(const std::vector<Cylinder>& truth, double speed_mm_s) {
  const auto dets = make_model_detector()->detect(scan(truth, speed_mm_s), detection_params(sim_cell().bin));
  for (const auto& t : truth) {
    const int k = nearest(dets, t);
    REQUIRE(k >= 0);
    const Detection& d = dets[static_cast<std::size_t>(k)];
    CHECK((d.pose.center_mm - t.center_mm).norm() < 0.3);
    CHECK(d.axial_position_observed);
    CHECK(d.axial_uncertainty_mm <= 0.3);
    // The stretch reported as its own lies on the true pellet.
    REQUIRE(d.observed_run_hi_mm > d.observed_run_lo_mm);
    for (double s : {d.observed_run_lo_mm, d.observed_run_hi_mm})
      CHECK(std::abs((d.pose.center_mm + s * d.pose.axis - t.center_mm).dot(t.axis)) <= 0.5 * t.length_mm + 0.3);
  }
}

}  // namespace

TEST_CASE("model on scanner-model clouds: a parallel neighbour beside an end does not lengthen the run",
          "[model][sim]") {
  // From the default demo bin (seed 1): two parallel lying pellets 10.9 mm apart across, 16.9
  // along. Each one's cylinder, extended past its end, meets the other's mantle along a line 65
  // deg from the top: the mantle run went 6 mm on into the neighbour and both were guesses
  // (+-3 mm, not pickable) in every scan until one of them was turned out by a recovery pass.
  const BinSpec& bin = sim_cell().bin;
  for (double azimuth : {0.0, -35.0, 90.0}) {
    const double a = azimuth * std::numbers::pi / 180;
    const Eigen::Vector2d along(std::cos(a), std::sin(a)), across(-std::sin(a), std::cos(a));
    const Eigen::Vector2d p = Eigen::Vector2d(500, 0), q = p + 16.9 * along + 10.9 * across;
    INFO("azimuth " << azimuth);
    check_placed_by_data({on_floor(p.x(), p.y(), 90, azimuth, bin), on_floor(q.x(), q.y(), 90, azimuth, bin)}, 250);
  }
}

TEST_CASE("model on scanner-model clouds: a crosswise neighbour at an end does not lengthen the run", "[model][sim]") {
  // A pellet lying across the end of another, off to one side (its axis 10 mm from the first's
  // line): where its mantle meets the first's extended cylinder the run went on 4-6 mm past the
  // end. The top band of the first mantle stops at its end.
  const BinSpec& bin = sim_cell().bin;
  for (double side : {-1.0, 1.0}) {
    INFO("side " << side);
    check_placed_by_data({on_floor(495, 0, 90, 0, bin), on_floor(495 + 8 + 6.05, side * 10, 90, 90, bin)}, 250);
  }
}
