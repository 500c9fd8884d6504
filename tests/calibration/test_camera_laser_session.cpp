// Camera to laser as the command runs it: a simulated session (the robot carries the scanner,
// true mount 1.5 mm / 0.8 deg off the sim cell's nominal, to 10 poses over boards below the fixed
// camera), the planes carried into the flange frame, the mount against the session's truth; the
// session file's round trip and its bad input.
#include <catch2/catch.hpp>

#include <cmath>

#include "core/calibration/camera_laser.h"
#include "core/calibration/camera_laser_session_json.h"
#include "core/common/error.h"
#include "sim_hal/calibration/camera_laser_session_sim.h"
#include "sim_hal/calibration/sphere_session_sim.h"
#include "tests/calibration/refusal.h"
#include "tests/calibration/session_file_checks.h"

using namespace pelletcell;

namespace {

const KukaFrame kCamera{500, 0, 900, 0, 0, 180};  // config/sim-cell.yaml
const KukaFrame kNominal{0, 0, 60, 90, 0, 0};

KukaFrame true_mount(std::uint64_t seed) { return offset_mount(kNominal, 1.5, 0.8, seed); }

std::string refusal(const std::vector<LaserPlaneView>& v) {
  return test::refusal_of([&] { calibrate_camera_laser(v); });
}

double norm3(const std::array<double, 6>& s, int first) {
  const auto i = static_cast<std::size_t>(first);
  return std::sqrt(s[i] * s[i] + s[i + 1] * s[i + 1] + s[i + 2] * s[i + 2]);
}

const char* const kMinimal = R"({"format": "pelletcell-camera-laser-calibration", "version": 1,
  "T_base_camera": {"x": 500, "y": 0, "z": 900, "a": 0, "b": 0, "c": 180},
  "views": [{"T_base_flange": {"x": 500, "y": 0, "z": 450, "a": 0, "b": 0, "c": 180},
             "T_camera_board": {"x": 10, "y": 5, "z": 690, "a": 0, "b": 0, "c": 180},
             "points_xz_mm": [[0.5, 228.1], [-0.5, 228.2]]}]})";

using test::replace;

void require_error(const std::string& text, const std::string& fragment) {
  test::require_file_error(parse_camera_laser_session, text, fragment);
}

}  // namespace

TEST_CASE("camera-laser session: the simulated views are consistent with the truth", "[calibration][camera_laser]") {
  CameraLaserSessionPlan plan;
  plan.board.noise_mm = 0;
  const auto sim = simulate_camera_laser_session(kCamera, true_mount(1), plan, 1);
  REQUIRE(sim.session.views.size() == 10);
  const Eigen::Isometry3d T_base_camera = to_isometry(kCamera), X = to_isometry(true_mount(1));
  for (std::size_t i = 0; i < sim.session.views.size(); ++i) {
    const auto& v = sim.session.views[i];
    // No robot error: the reported flange pose is the true one.
    CHECK(translation_distance_mm(to_isometry(v.T_base_flange), sim.T_base_flange[i]) < 1e-9);
    CHECK(v.p_sensor_mm.size() > 50);
    // Every laser point, through the true mount and flange pose, lies on the board the camera saw,
    // inside the board, and the board is below the camera facing it.
    const Eigen::Isometry3d T_camera_board = to_isometry(v.T_camera_board);
    for (const auto& p : v.p_sensor_mm) {
      const Eigen::Vector3d b = T_camera_board.inverse() * T_base_camera.inverse() * sim.T_base_flange[i] * X * p;
      CHECK(std::abs(b.z()) < 1e-6);
      CHECK(std::abs(b.x()) <= 125 + 1e-6);
      CHECK(std::abs(b.y()) <= 87.5 + 1e-6);
    }
    const Eigen::Isometry3d T_base_board = T_base_camera * T_camera_board;
    CHECK(T_base_board.translation().z() > 0);
    CHECK(T_base_board.translation().z() < 400);
    CHECK((T_base_board.translation().head<2>() - Eigen::Vector2d(500, 0)).norm() < 200);
    CHECK(T_camera_board.linear().col(2).z() < 0);  // board +z towards the camera
  }
}

TEST_CASE("camera-laser session: exact data give the true mount in the flange frame", "[calibration][camera_laser]") {
  CameraLaserSessionPlan plan;
  plan.board.noise_mm = 0;
  for (const std::uint64_t seed : {1, 2, 3}) {
    const auto sim = simulate_camera_laser_session(kCamera, true_mount(seed), plan, seed);
    const auto r = calibrate_camera_laser(flange_frame_views(sim.session));
    const Eigen::Isometry3d X = to_isometry(true_mount(seed));
    CHECK(translation_distance_mm(r.T_A_sensor, X) < 1e-6);
    CHECK(rotation_distance_deg(r.T_A_sensor, X) < 1e-6);
  }
}

TEST_CASE("camera-laser session: noise and plane errors within stated bounds", "[calibration][camera_laser]") {
  // Range noise 0.012 mm with exact planes: the covariance's own assumption, 4 sigma. With the
  // camera's plane error (0.01 deg / 0.02 mm per view) and robot error (0.03 mm / 0.01 deg) the
  // covariance under-states (errors shared by a view's points); the bounds hold the bench's
  // figures (100 seeds: mean 0.45 mm / 0.11 deg, max 2.2 mm / 0.48 deg): a ~1 mm cross-check.
  double worst_t = 0, worst_r = 0, worst_pt = 0, worst_pr = 0, sum_pt = 0, sum_pr = 0;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    CameraLaserSessionPlan plan;
    const KukaFrame truth = true_mount(seed);
    const Eigen::Isometry3d X = to_isometry(truth);
    const auto r = calibrate_camera_laser(flange_frame_views(simulate_camera_laser_session(kCamera, truth, plan, seed).session));
    const double et = translation_distance_mm(r.T_A_sensor, X), er = rotation_distance_deg(r.T_A_sensor, X);
    CHECK(et < 4 * norm3(r.sigma, 0));
    CHECK(er < 4 * norm3(r.sigma, 3));
    worst_t = std::max(worst_t, et);
    worst_r = std::max(worst_r, er);
    plan.board.plane_error_deg = 0.01;
    plan.board.plane_error_mm = 0.02;
    plan.flange_error_mm = 0.03;
    plan.flange_error_deg = 0.01;
    const auto rp = calibrate_camera_laser(flange_frame_views(simulate_camera_laser_session(kCamera, truth, plan, seed).session));
    worst_pt = std::max(worst_pt, translation_distance_mm(rp.T_A_sensor, X));
    worst_pr = std::max(worst_pr, rotation_distance_deg(rp.T_A_sensor, X));
    sum_pt += translation_distance_mm(rp.T_A_sensor, X);
    sum_pr += rotation_distance_deg(rp.T_A_sensor, X);
  }
  INFO("range noise only: worst " << worst_t << " mm " << worst_r << " deg; with plane and robot error: worst "
                                  << worst_pt << " mm " << worst_pr << " deg, mean " << sum_pt / 10 << " mm "
                                  << sum_pr / 10 << " deg");
  // Measured: worst 0.059 mm / 0.017 deg; with plane and robot error worst 0.88 mm / 0.21 deg.
  CHECK(worst_t < 0.1);
  CHECK(worst_r < 0.03);
  CHECK(sum_pt / 10 < 0.8);
  CHECK(sum_pr / 10 < 0.2);
  CHECK(worst_pt < 2.5);
  CHECK(worst_pr < 0.6);
}

TEST_CASE("camera-laser session: boards parallel in the flange frame are refused", "[calibration][camera_laser]") {
  // The sensor straight down at every pose (turned about its axis only) over boards square to
  // the line: every plane has the same normal in the flange frame.
  CameraLaserSessionPlan plan;
  plan.max_view_tilt_deg = 0;
  plan.board.max_tilt_deg = 0;
  const auto sim = simulate_camera_laser_session(kCamera, true_mount(1), plan, 1);
  const std::string msg = refusal(flange_frame_views(sim.session));
  INFO(msg);
  CHECK(msg.find("do not constrain") != std::string::npos);
  plan = CameraLaserSessionPlan{};
  plan.views = 4;
  CHECK(refusal(flange_frame_views(simulate_camera_laser_session(kCamera, true_mount(1), plan, 1).session))
            .find("at least 5 board views") != std::string::npos);
}

TEST_CASE("camera-laser session json: round trip and bad input", "[calibration][camera_laser]") {
  CameraLaserSessionPlan plan;
  plan.views = 3;
  auto sim = simulate_camera_laser_session(kCamera, true_mount(2), plan, 2);
  sim.session.nominal_T_flange_sensor = kNominal;
  const CameraLaserSession back = parse_camera_laser_session(format_camera_laser_session(sim.session), "s.json");
  REQUIRE(back.views.size() == 3);
  REQUIRE(back.true_T_flange_sensor.has_value());
  REQUIRE(back.nominal_T_flange_sensor.has_value());
  CHECK(translation_distance_mm(to_isometry(*back.true_T_flange_sensor), to_isometry(true_mount(2))) < 1e-9);
  for (std::size_t i = 0; i < 3; ++i) {
    const auto &a = sim.session.views[i], &b = back.views[i];
    CHECK(translation_distance_mm(to_isometry(a.T_base_flange), to_isometry(b.T_base_flange)) < 1e-9);
    CHECK(rotation_distance_deg(to_isometry(a.T_camera_board), to_isometry(b.T_camera_board)) < 1e-9);
    REQUIRE(a.p_sensor_mm.size() == b.p_sensor_mm.size());
    CHECK((a.p_sensor_mm.back() - b.p_sensor_mm.back()).norm() < 1e-12);
  }
  const CameraLaserSession m = parse_camera_laser_session(kMinimal, "s.json");
  CHECK(m.views.at(0).p_sensor_mm.at(1).z() == 228.2);
  CHECK_FALSE(m.nominal_T_flange_sensor.has_value());

  require_error("{", "s.json: not valid JSON");
  require_error(replace(kMinimal, "camera-laser-calibration", "sphere-calibration"), "format: expected");
  require_error(replace(kMinimal, "\"version\": 1", "\"version\": 2"), "version: expected 1");
  require_error(replace(kMinimal, "\"T_base_camera\"", "\"T_base_cam\""), "top level: unknown key \"T_base_cam\"");
  require_error(replace(kMinimal, "\"T_base_camera\": {\"x\": 500, ", "\"T_base_camera\": {"),
                "T_base_camera: missing key \"x\"");
  require_error(replace(kMinimal, "\"T_camera_board\"", "\"T_base_board\""), "views[0]: unknown key \"T_base_board\"");
  require_error(replace(kMinimal, "\"T_camera_board\": {\"x\": 10", "\"T_camera_board\": {\"x\": \"10\""),
                "views[0].T_camera_board.x: expected a number, got string");
  require_error(replace(kMinimal, "[0.5, 228.1]", "[0.5]"), "views[0].points_xz_mm[0]: expected [x, z]");
  require_error(replace(kMinimal, "[-0.5, 228.2]", "[-0.5, null]"), "views[0].points_xz_mm[1]: expected a number");
  require_error(replace(kMinimal, "\"points_xz_mm\": [[0.5, 228.1], [-0.5, 228.2]]", "\"points_xz_mm\": 3"),
                "views[0].points_xz_mm: expected an array");
  require_error(replace(kMinimal, ", \"c\": 180},\n             \"T_camera_board\"", ", \"c\": 180, \"w\": 1},\n             \"T_camera_board\""),
                "views[0].T_base_flange: unknown key \"w\"");
  require_error(replace(kMinimal, "\"views\": [{", "\"views\": [7, {"), "views[0]: expected an object");
  require_error(R"({"format": "pelletcell-camera-laser-calibration", "version": 1, "views": []})",
                "top level: missing key \"T_base_camera\"");
  require_error(replace(kMinimal, "\"T_camera_board\": {\"x\": 10, \"y\": 5, ", "\"T_camera_board\": {\"y\": 5, "),
                "views[0].T_camera_board: missing key \"x\"");
}
