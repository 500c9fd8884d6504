// The bin ends without its confirming scan only when the last batch's scan proves the batch is
// all the bin holds (core/cell/empty_proof.h), checked against the world's truth: bins built
// pellet by pellet where the proof holds and the world is really empty after the batch, and
// bins where it must not hold (a pellet under another, one leaning, points no detection
// explains, a failed pick) and the rescan finds what is left.
#include <catch2/catch.hpp>
#include <string>

#include "core/cell/empty_proof.h"
#include "core/cell/scan_views.h"
#include "core/geometry/cylinder_surface.h"
#include "harness.h"
#include "sim_hal/world/scene.h"
#include "world_devices.h"

using namespace pelletcell;
using namespace pelletcell::cell;
using namespace pelletcell::cell::testing;

namespace {

struct Placed {
  Eigen::Vector3d center_mm;
  Eigen::Vector3d axis;
};

sim::Scene scene_of(const CellConfig& config, const std::vector<Placed>& pellets) {
  sim::Scene scene;
  scene.pellet = config.pellet;
  scene.bin = config.bin;
  scene.classification = config.classification;
  for (std::size_t i = 0; i < pellets.size(); ++i) {
    scene.pellets.push_back(sim::make_pellet_truth(static_cast<int>(i), pellets[i].center_mm, pellets[i].axis,
                                                   config.pellet, config.classification));
  }
  sim::update_exposed_fractions(scene);
  return scene;
}

// Lying on the floor along `axis` (horizontal), standing on it.
Placed lying(const CellConfig& c, double x, double y, const Eigen::Vector3d& axis = Eigen::Vector3d::UnitY()) {
  return {{x, y, c.bin.floor_z_mm + 0.5 * c.pellet.diameter_mm}, axis};
}
Placed standing(const CellConfig& c, double x, double y) {
  return {{x, y, c.bin.floor_z_mm + 0.5 * c.pellet.length_mm}, Eigen::Vector3d::UnitZ()};
}

struct Run {
  CellConfig config = sim_cell_config();
  WorldCellDevices devices;
  MemoryJournalStore store;
  Recorder recorder;
  CellController controller;
  explicit Run(const std::vector<Placed>& pellets)
      : devices(config, scene_of(config, pellets), 11), controller(config, devices, store, recorder) {
    recorder.controller = &controller;
  }
  void run() {
    REQUIRE(controller.command("start").empty());
    controller.run();
  }
  std::string end_cause() const {
    std::string cause;
    for (const auto& j : recorder.events)
      if (j["kind"] == "state" && (j["to"] == "bin_empty" || j["to"] == "nothing_pickable")) cause = j["cause"];
    return cause;
  }
  std::string proof_of_scan(std::size_t i) const {
    const auto scans = recorder.of_kind("scan");
    if (i >= scans.size() || !scans[i].contains("empty_proof")) return "";
    return scans[i]["empty_proof"];
  }
};

bool starts_with(const std::string& s, const std::string& prefix) { return s.rfind(prefix, 0) == 0; }

}  // namespace

TEST_CASE("config: the sim cell infers an empty bin", "[cell][empty_proof]") {
  CHECK(sim_cell_config().picking.infer_empty);
}

TEST_CASE("pellets apart on the floor: one scan, the batch picked, the bin empty without a rescan",
          "[cell][empty_proof]") {
  const CellConfig config = sim_cell_config();
  Run run({lying(config, 480, -10), lying(config, 520, 15, Eigen::Vector3d::UnitX()), standing(config, 500, -20)});
  run.run();
  INFO("end: " << run.end_cause() << " / proof: " << run.proof_of_scan(0));
  CHECK(run.recorder.entered("bin_empty"));
  CHECK(starts_with(run.end_cause(), "inferred from scan 0: "));
  CHECK(starts_with(run.proof_of_scan(0), "holds: "));
  // World truth: nothing left, everything in a tube; one scan only.
  CHECK(run.devices.world().pile().pellets.empty());
  CHECK(run.devices.inserted_in_tubes() == 3);
  CHECK(run.controller.status().counters.scans == 1);
  CHECK(run.devices.scans == static_cast<int>(run.config.picking.scan_passes.size()));
}

TEST_CASE("without picking.infer_empty the same bin takes its confirming scan", "[cell][empty_proof]") {
  CellConfig config = sim_cell_config();
  config.picking.infer_empty = false;
  WorldCellDevices devices(config, scene_of(config, {lying(config, 480, -10), standing(config, 500, -20)}), 11);
  MemoryJournalStore store;
  Recorder recorder;
  CellController controller(config, devices, store, recorder);
  recorder.controller = &controller;
  REQUIRE(controller.command("start").empty());
  controller.run();
  CHECK(recorder.entered("bin_empty"));
  CHECK(controller.status().counters.scans == 2);
  CHECK(devices.world().pile().pellets.empty());
}

TEST_CASE("a pellet lying on another: no inference, the rescan finds the one below", "[cell][empty_proof]") {
  const CellConfig config = sim_cell_config();
  const double d = config.pellet.diameter_mm;
  // Crossed: the upper one lies on the lower one's mantle, its lowest point a diameter up.
  Placed below = lying(config, 500, 0, Eigen::Vector3d::UnitX());
  Placed above{{500, 0, config.bin.floor_z_mm + 1.5 * d + 0.05}, Eigen::Vector3d::UnitY()};
  Run run({below, above});
  run.run();
  INFO("end: " << run.end_cause() << " / proof: " << run.proof_of_scan(0));
  CHECK_FALSE(starts_with(run.end_cause(), "inferred"));
  CHECK(run.controller.status().counters.scans >= 2);
  // Never bin_empty with a pellet in the world.
  CHECK(run.recorder.entered("bin_empty") == run.devices.world().pile().pellets.empty());
  CHECK(run.devices.inserted_in_tubes() + static_cast<int>(run.devices.world().pile().pellets.size()) == 2);
  CHECK(run.devices.inserted_in_tubes() == 2);
}

TEST_CASE("the proof refuses a stack, a leaning pellet and points no detection explains", "[cell][empty_proof]") {
  const CellConfig config = sim_cell_config();
  const auto detection_of = [&](const Placed& p) {
    Detection det;
    det.pose.center_mm = p.center_mm;
    det.pose.axis = canonical_axis(p.axis.normalized());
    det.pose.radius_mm = 0.5 * config.pellet.diameter_mm;
    det.pose.length_mm = config.pellet.length_mm;
    det.cls = classify_tilt(tilt_deg(det.pose.axis));
    return det;
  };
  const auto cloud_of = [&](const std::vector<Detection>& dets) {
    PointCloud cloud;  // each pellet's upper surface, as a scan from above shows it
    for (const Detection& det : dets)
      for (const Eigen::Vector3d& p : sample_surface(det.pose, 0.4))
        if (surface_normal_near(det.pose, p).z() > 0.3) cloud.points_base_mm.push_back(p.cast<float>());
    return cloud;
  };
  const std::vector<int> passes = config.picking.scan_passes;
  const std::vector<Detection> apart = {detection_of(lying(config, 480, -10)), detection_of(standing(config, 520, 15))};
  const EmptyProof holds = empty_once_picked(config, cloud_of(apart), apart, {0, 1}, passes);
  INFO(holds.why);
  CHECK(holds.holds);

  // Not the whole batch.
  CHECK_FALSE(empty_once_picked(config, cloud_of(apart), apart, {0}, passes).holds);

  // A pellet on another: the upper one's lowest point is a diameter above the floor.
  const double d = config.pellet.diameter_mm;
  const std::vector<Detection> stack = {
      detection_of(lying(config, 500, 0, Eigen::Vector3d::UnitX())),
      detection_of({{500, 0, config.bin.floor_z_mm + 1.5 * d + 0.05}, Eigen::Vector3d::UnitY()})};
  const EmptyProof stacked = empty_once_picked(config, cloud_of(stack), stack, {0, 1}, passes);
  CHECK_FALSE(stacked.holds);
  CHECK(stacked.why.find("does not rest on the floor") != std::string::npos);

  // Leaning 20 deg (one end on the floor, the other up on something): something may be under it.
  const double tilt = 20.0 * 3.14159265358979 / 180;
  const Eigen::Vector3d axis(std::cos(tilt), 0, std::sin(tilt));
  Detection leaning = detection_of({{500, 0, 0}, axis});
  leaning.pose.center_mm.z() += config.bin.floor_z_mm - lowest_z(leaning.pose);  // low rim on the floor
  REQUIRE(lowest_z(leaning.pose) == Approx(config.bin.floor_z_mm));
  const EmptyProof leans = empty_once_picked(config, cloud_of({leaning}), {leaning}, {0}, passes);
  CHECK_FALSE(leans.holds);
  CHECK(leans.why.find("deg off level") != std::string::npos);

  // A small blob of points (3 x 3 mm, 5 mm up) that no detection explains: it could be a pellet.
  PointCloud blob = cloud_of(apart);
  for (double x = 0; x < 3; x += 0.3)
    for (double y = 0; y < 3; y += 0.3)
      blob.points_base_mm.emplace_back(static_cast<float>(540 + x), static_cast<float>(-25 + y),
                                       static_cast<float>(config.bin.floor_z_mm + 5));
  const EmptyProof unexplained = empty_once_picked(config, blob, apart, {0, 1}, passes);
  CHECK_FALSE(unexplained.holds);
  CHECK(unexplained.why.find("no detection explains") != std::string::npos);

  // A view that leaves a wall strip dark cannot prove the floor empty.
  CHECK_FALSE(empty_once_picked(config, cloud_of(apart), apart, {0, 1}, {0}).holds);
}

TEST_CASE("a shadow a batch pellet casts is a place a pellet could hide", "[cell][empty_proof]") {
  const CellConfig config = sim_cell_config();
  // Two standing pellets close together: between and beside them the views are cut off low down.
  const double r = 0.5 * config.pellet.diameter_mm;
  const std::vector<Cylinder> standing_pair = {
      Cylinder{{500, 0, config.bin.floor_z_mm + 8}, Eigen::Vector3d::UnitZ(), r, config.pellet.length_mm},
      Cylinder{{500, 2 * r + 5, config.bin.floor_z_mm + 8}, Eigen::Vector3d::UnitZ(), r, config.pellet.length_mm}};
  const FloorCoverage open = floor_coverage(config, config.picking.scan_passes, {}, 0);
  CHECK(open.complete());
  const FloorCoverage with_pair = floor_coverage(config, config.picking.scan_passes, standing_pair, 0.0);
  CHECK(with_pair.samples < open.samples);  // inside the pellets is no place to look
  CHECK_FALSE(with_pair.unseen.empty());     // right beside them, low down, is dark
}

TEST_CASE("a failed pick attempt: no inference, the rescan shows the bin", "[cell][empty_proof]") {
  const CellConfig config = sim_cell_config();
  Run run({lying(config, 480, -10), lying(config, 525, 10, Eigen::Vector3d::UnitX())});
  run.devices.world().inject_leak(run.devices.now_ns());  // no vacuum-ok until cleared
  run.recorder.on_event_hook = [&](const nlohmann::json& e) {
    if (e["kind"] == "pick" && e["ok"] == false) run.devices.world().clear_faults();
    return false;
  };
  run.run();
  INFO("end: " << run.end_cause() << " / proof: " << run.proof_of_scan(0));
  CHECK(starts_with(run.proof_of_scan(0), "holds: "));  // the scan alone would have proved it
  CHECK(run.controller.status().counters.failed_picks == 1);
  CHECK(run.recorder.entered("bin_empty"));
  CHECK_FALSE(starts_with(run.end_cause(), "inferred"));
  CHECK(run.controller.status().counters.scans == 2);
  CHECK(run.devices.world().pile().pellets.empty());
}

namespace {

// Tilted `deg` from vertical about y, its lowest rim on the floor at (x, y).
Placed tilted_on_floor(const CellConfig& c, double x, double y, double deg) {
  const double t = deg * 3.14159265358979 / 180;
  Placed p{{x, y, 0}, Eigen::Vector3d(std::sin(t), 0, std::cos(t))};
  Cylinder cyl{p.center_mm, p.axis, 0.5 * c.pellet.diameter_mm, c.pellet.length_mm};
  p.center_mm.z() = c.bin.floor_z_mm - lowest_z(cyl);
  return p;
}

}  // namespace

TEST_CASE("a batch that leaves only a pellet no face of which the cup can reach ends nothing_pickable at once",
          "[cell][empty_proof]") {
  const CellConfig config = sim_cell_config();
  // 40 deg from vertical: the cap 40 deg off, the mantle's top line 50: both beyond cup_max_tilt 30.
  Run run({lying(config, 470, -15), lying(config, 485, 15, Eigen::Vector3d::UnitX()), tilted_on_floor(config, 530, 0, 40)});
  run.run();
  INFO("end: " << run.end_cause() << " / proof: " << run.proof_of_scan(0));
  CHECK(run.recorder.entered("nothing_pickable"));
  CHECK(starts_with(run.end_cause(), "inferred from scan 0: only detection"));
  CHECK(run.controller.status().counters.scans == 1);
  // World truth: the two picked, the leaning one still there, unmoved enough to stay refused.
  CHECK(run.devices.inserted_in_tubes() == 2);
  REQUIRE(run.devices.world().pile().pellets.size() == 1);
  CHECK(run.devices.world().pile().pellets[0].pose.center_mm.x() == Approx(530).margin(1.0));
}

TEST_CASE("only_unpickable_left refuses a pellet within reach of the cup's tilt or beside the batch",
          "[cell][empty_proof]") {
  const CellConfig config = sim_cell_config();
  const PickParams params = pick_params_from_config(config);
  const auto detection_of = [&](const Placed& p) {
    Detection det;
    det.pose = Cylinder{p.center_mm, canonical_axis(p.axis.normalized()), 0.5 * config.pellet.diameter_mm,
                        config.pellet.length_mm};
    det.cls = classify_tilt(tilt_deg(det.pose.axis));
    return det;
  };
  const auto cloud_of = [&](const std::vector<Detection>& dets) {
    PointCloud cloud;
    for (const Detection& det : dets)
      for (const Eigen::Vector3d& p : sample_surface(det.pose, 0.4))
        if (surface_normal_near(det.pose, p).z() > 0.3) cloud.points_base_mm.push_back(p.cast<float>());
    return cloud;
  };
  const auto plan_of = [&](const std::vector<Detection>& dets) {
    PickPlan plan;
    plan.picks.resize(dets.size());
    const Detection& first = dets[0];
    plan.picks[0].pick_point_mm = first.pose.center_mm + first.pose.radius_mm * Eigen::Vector3d::UnitZ();
    plan.picks[0].approach = Eigen::Vector3d::UnitZ();
    plan.picks[0].pickable = true;
    plan.batch = {0};
    return plan;
  };
  const std::vector<int> passes = config.picking.scan_passes;
  const std::vector<Detection> far = {detection_of(lying(config, 470, -15)), detection_of(tilted_on_floor(config, 530, 0, 40))};
  const EmptyProof holds = only_unpickable_left(config, params, cloud_of(far), far, plan_of(far), passes);
  INFO(holds.why);
  CHECK(holds.holds);
  // 31 deg: the cap within 2 deg of the cup's limit, a better pose estimate could make it pickable.
  const std::vector<Detection> near_limit = {detection_of(lying(config, 470, -15)),
                                             detection_of(tilted_on_floor(config, 530, 0, 31))};
  CHECK_FALSE(only_unpickable_left(config, params, cloud_of(near_limit), near_limit, plan_of(near_limit), passes).holds);
  // Leaning right beside the batch pellet: its pick may push it.
  const std::vector<Detection> beside = {detection_of(lying(config, 500, 0)),
                                         detection_of(tilted_on_floor(config, 500 + 0.5 * config.pellet.diameter_mm + 8, 0, 40))};
  const EmptyProof pushed = only_unpickable_left(config, params, cloud_of(beside), beside, plan_of(beside), passes);
  CHECK_FALSE(pushed.holds);
  CHECK(pushed.why.find("within 2 mm") != std::string::npos);
}
