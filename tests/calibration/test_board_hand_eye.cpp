// Board-on-flange hand-eye (AX = ZB) against simulator truth: the sim cell's camera (500, 0, 900,
// 0, 0, 180) fixed, the board held on the flange at a true T_flange_board 5 mm / 3 deg off its
// drawing value, presented at views inside the picture (plan_board_views: 450-650 mm away, tilted
// 10-30 deg about random axes, turned up to 60 deg); the camera's board pose and the robot's
// flange pose with Gaussian errors. Both T_base_camera and T_flange_board must come out.
#include <catch2/catch.hpp>

#include <cmath>

#include "core/calibration/board_hand_eye.h"
#include "core/common/error.h"
#include "sim_hal/calibration/board_hand_eye_sim.h"
#include "tests/calibration/refusal.h"

using namespace pelletcell;

namespace {

// The drawing's value (board centre on the flange axis, 10 mm out) moved by 5 mm / 3 deg.
Eigen::Isometry3d true_flange_board() { return to_isometry({-95.2, -60.1, 13.4, 1.8, -2.0, 1.1}); }

// The residual's points: the corners of the 9 x 6 pattern (25 mm) and its centre.
std::vector<Eigen::Vector3d> board_points() {
  return {{0, 0, 0}, {200, 0, 0}, {0, 125, 0}, {200, 125, 0}, {100, 62.5, 0}};
}

SimulatedBoardHandEye simulate(const BoardViewPlan& plan, const BoardHandEyeErrors& e, std::uint64_t seed) {
  return simulate_board_hand_eye(sim_cell_camera(), CheckerboardTarget{}, plan, true_flange_board(), e, seed);
}

std::string refusal(const SimulatedBoardHandEye& s) {
  return test::refusal_of([&] { calibrate_board_hand_eye(s.T_base_flange, s.T_camera_board, board_points()); });
}

}  // namespace

TEST_CASE("board hand-eye: the simulated poses close the loop", "[calibration][hand_eye]") {
  const auto s = simulate(BoardViewPlan{}, {}, 1);
  REQUIRE(s.T_base_flange.size() == 10);
  for (std::size_t i = 0; i < s.T_base_flange.size(); ++i) {
    // A X = Z B exactly without errors, and the camera sees the board it was planned to.
    const Eigen::Isometry3d lhs = s.T_base_flange[i] * true_flange_board();
    const Eigen::Isometry3d rhs = sim_cell_camera().T_base_camera * s.T_camera_board[i];
    CHECK(translation_distance_mm(lhs, rhs) < 1e-9);
    CHECK(rotation_distance_deg(lhs, rhs) < 1e-9);
    CHECK(translation_distance_mm(rhs, s.T_base_board[i]) < 1e-9);
  }
}

TEST_CASE("board hand-eye: exact poses give both transforms exactly", "[calibration][hand_eye]") {
  for (const int views : {5, 10}) {
    BoardViewPlan plan;
    plan.views = views;
    const auto s = simulate(plan, {}, 2);
    const auto r = calibrate_board_hand_eye(s.T_base_flange, s.T_camera_board, board_points());
    CHECK(translation_distance_mm(r.T_base_camera, sim_cell_camera().T_base_camera) < 1e-6);
    CHECK(rotation_distance_deg(r.T_base_camera, sim_cell_camera().T_base_camera) < 1e-6);
    CHECK(translation_distance_mm(r.T_flange_board, true_flange_board()) < 1e-6);
    CHECK(rotation_distance_deg(r.T_flange_board, true_flange_board()) < 1e-6);
    // The closed form alone is exact on exact data too.
    CHECK(translation_distance_mm(r.closed_form_T_base_camera, sim_cell_camera().T_base_camera) < 1e-6);
    CHECK(translation_distance_mm(r.closed_form_T_flange_board, true_flange_board()) < 1e-6);
    CHECK(r.rms_mm < 1e-6);
    CHECK(r.poses == views);
  }
}

TEST_CASE("board hand-eye: with camera and robot errors within the covariance", "[calibration][hand_eye]") {
  // Camera 0.1 mm / 0.02 deg per axis of the board pose (calibrate-camera's per-view scatter is
  // of that size), robot 0.03 mm / 0.01 deg per axis; 10 views, 20 seeds.
  const BoardHandEyeErrors e{0.1, 0.02, 0.03, 0.01};
  double worst_cam = 0, worst_board = 0, worst_cam_deg = 0, worst_board_deg = 0;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const auto s = simulate(BoardViewPlan{}, e, seed);
    const auto r = calibrate_board_hand_eye(s.T_base_flange, s.T_camera_board, board_points());
    const double ec = translation_distance_mm(r.T_base_camera, sim_cell_camera().T_base_camera);
    const double eb = translation_distance_mm(r.T_flange_board, true_flange_board());
    const double ecd = rotation_distance_deg(r.T_base_camera, sim_cell_camera().T_base_camera);
    const double ebd = rotation_distance_deg(r.T_flange_board, true_flange_board());
    INFO("seed " << seed << ": camera " << ec << " mm " << ecd << " deg (sigma " << r.camera_sigma_mm << ", "
                 << r.camera_sigma_deg << "), board " << eb << " mm " << ebd << " deg (sigma " << r.board_sigma_mm
                 << ", " << r.board_sigma_deg << ")");
    CHECK(ec < 4 * r.camera_sigma_mm);
    CHECK(eb < 4 * r.board_sigma_mm);
    CHECK(ecd < 4 * r.camera_sigma_deg);
    CHECK(ebd < 4 * r.board_sigma_deg);
    // The refinement does not lose against the closed form on the data it was given.
    CHECK(r.rms_mm < 0.5);
    worst_cam = std::max(worst_cam, ec);
    worst_board = std::max(worst_board, eb);
    worst_cam_deg = std::max(worst_cam_deg, ecd);
    worst_board_deg = std::max(worst_board_deg, ebd);
  }
  INFO("worst: camera " << worst_cam << " mm " << worst_cam_deg << " deg, board " << worst_board << " mm "
                        << worst_board_deg << " deg");
  // Measured: camera 0.87 mm / 0.10 deg, board 0.28 mm / 0.10 deg worst. With 10-30 deg tilts
  // the board's and the camera's rotations partly trade (they would entirely for one
  // orientation): sigma ~0.35 mm / 0.05 deg for the camera, several times the per-view error / sqrt(n).
  CHECK(worst_cam < 1.5);
  CHECK(worst_board < 1.0);
  CHECK(worst_cam_deg < 0.2);
  CHECK(worst_board_deg < 0.2);
}

TEST_CASE("board hand-eye: motions that do not constrain it are refused", "[calibration][hand_eye]") {
  BoardViewPlan plan;
  plan.views = 4;
  CHECK(refusal(simulate(plan, {}, 3)).find("at least 5 poses") != std::string::npos);
  // Boards all square to the camera, turned about their normal only: one rotation axis.
  plan = BoardViewPlan{};
  plan.min_tilt_deg = plan.max_tilt_deg = 0;
  std::string msg = refusal(simulate(plan, {}, 3));
  INFO(msg);
  CHECK(msg.find("about one axis only") != std::string::npos);
  // A 1 deg wobble on top: still one axis in all but name.
  plan.max_tilt_deg = 1;
  msg = refusal(simulate(plan, {0.1, 0.02, 0.03, 0.01}, 3));
  INFO(msg);
  CHECK(msg.find("about one axis only") != std::string::npos);
  // Hardly any rotation at all.
  plan = BoardViewPlan{};
  plan.min_tilt_deg = 1;
  plan.max_tilt_deg = 2;
  plan.max_turn_deg = 2;
  msg = refusal(simulate(plan, {}, 3));
  INFO(msg);
  CHECK(msg.find("turns by at most") != std::string::npos);
  // A flange pose that belongs to another view: refused by the RMS, naming a pose.
  auto s = simulate(BoardViewPlan{}, {}, 4);
  std::swap(s.T_base_flange[3], s.T_base_flange[6]);
  msg = refusal(s);
  INFO(msg);
  CHECK(msg.find("RMS") != std::string::npos);
  // Bad input is an error, not a refusal.
  s = simulate(BoardViewPlan{}, {}, 4);
  auto fewer = s.T_camera_board;
  fewer.pop_back();
  CHECK_THROWS_AS(calibrate_board_hand_eye(s.T_base_flange, fewer, board_points()), GeometryError);
  s.T_camera_board[2].translation().x() = std::nan("");
  CHECK_THROWS_AS(calibrate_board_hand_eye(s.T_base_flange, s.T_camera_board, board_points()), GeometryError);
  CHECK_THROWS_AS(calibrate_board_hand_eye(s.T_base_flange, s.T_camera_board, {{0, 0, 0}}), GeometryError);
}
