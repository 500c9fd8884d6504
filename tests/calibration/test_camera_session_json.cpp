// The camera calibration session file: round trip, the board pose through the flange, and bad
// input refused with the JSON path of the first bad element. Also the simulated view plan.
#include <catch2/catch.hpp>

#include "core/calibration/camera_session_json.h"
#include "core/common/error.h"
#include "sim_hal/calibration/camera_session_sim.h"

using namespace pelletcell;

namespace {

CameraSession sample_session() {
  CameraSession s;
  s.width_px = 1280;
  s.height_px = 1024;
  s.board = {3, 2, 20};
  s.T_flange_board = KukaFrame{-20, -10, 10, 0, 0, 0};
  s.truth = CameraSessionTruth{1400, 1401, 640, 512, {500, 0, 900, 0, 0, 180}, std::nullopt};
  CameraSessionView a;
  a.image = "view_00.pgm";
  a.T_base_board = KukaFrame{480, -10, 300, 5, -10, 3};
  CameraSessionView b;
  for (int k = 0; k < 6; ++k) b.corners_px.emplace_back(100.25 + k, 200.5 + 2 * k);
  b.T_base_flange = KukaFrame{500, 0, 290, 10, 20, 30};
  s.views = {a, b};
  return s;
}

std::string error_of(const std::string& text) {
  try {
    parse_camera_session(text, "s.json");
  } catch (const FileFormatError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("camera session: round trip and board pose through the flange", "[calibration][camera]") {
  const CameraSession s = sample_session();
  const std::string text = format_camera_session(s);
  const CameraSession p = parse_camera_session(text, "s.json");
  CHECK(p.width_px == 1280);
  CHECK(p.height_px == 1024);
  CHECK(p.board.inner_cols == 3);
  CHECK(p.board.square_mm == 20);
  REQUIRE(p.truth.has_value());
  CHECK(p.truth->fy_px == 1401);
  REQUIRE(p.views.size() == 2);
  CHECK(p.views[0].image == "view_00.pgm");
  CHECK(p.views[0].corners_px.empty());
  REQUIRE(p.views[1].corners_px.size() == 6);
  CHECK(p.views[1].corners_px[5].x() == 105.25);
  CHECK(p.views[1].corners_px[5].y() == 210.5);
  CHECK(format_camera_session(p) == text);
  // Board pose: given, or flange pose times T_flange_board.
  CHECK(translation_distance_mm(view_T_base_board(p, p.views[0]), to_isometry(*s.views[0].T_base_board)) < 1e-9);
  const Eigen::Isometry3d expect = to_isometry(*s.views[1].T_base_flange) * to_isometry(*s.T_flange_board);
  CHECK(translation_distance_mm(view_T_base_board(p, p.views[1]), expect) < 1e-9);
  CHECK(rotation_distance_deg(view_T_base_board(p, p.views[1]), expect) < 1e-9);
}

TEST_CASE("camera session: the true board on the flange survives the round trip", "[calibration][camera]") {
  CameraSession s = sample_session();
  REQUIRE(s.truth.has_value());
  CHECK_FALSE(parse_camera_session(format_camera_session(s), "s.json").truth->T_flange_board.has_value());
  s.truth->T_flange_board = KukaFrame{-95.5, -60.25, 13.5, 1.75, -2.0, 1.125};
  const CameraSession p = parse_camera_session(format_camera_session(s), "s.json");
  REQUIRE(p.truth->T_flange_board.has_value());
  CHECK(p.truth->T_flange_board->y_mm == -60.25);
  CHECK(p.truth->T_flange_board->c_deg == 1.125);
}

TEST_CASE("camera session: bad input names the element", "[calibration][camera]") {
  const std::string good = format_camera_session(sample_session());
  auto with = [&](const std::string& from, const std::string& to) {
    std::string t = good;
    const auto at = t.find(from);
    REQUIRE(at != std::string::npos);
    t.replace(at, from.size(), to);
    return t;
  };
  CHECK(error_of("{") .find("not valid JSON") != std::string::npos);
  CHECK(error_of("[]").find("top level: expected an object") != std::string::npos);
  CHECK(error_of(with("pelletcell-camera-calibration", "x")).find("format") != std::string::npos);
  CHECK(error_of(with("\"version\":1", "\"version\":2")).find("version: expected 1") != std::string::npos);
  CHECK(error_of(with("[1280,1024]", "[1280]")).find("image_size: expected [width, height]") != std::string::npos);
  CHECK(error_of(with("\"square_mm\":20.0", "\"square_mm\":-1")).find("board.square_mm: must be > 0") != std::string::npos);
  CHECK(error_of(with("\"inner_cols\":3", "\"inner_cols\":1")).find("board.inner_cols") != std::string::npos);
  CHECK(error_of(with("\"format\"", "\"colour\":1,\"format\"")).find("unknown key \"colour\"") != std::string::npos);
  // Corners: count, shape, outside the image.
  CHECK(error_of(with("[100.25,200.5],", "")).find("views[1].corners_px: expected 6 corners (3 x 2), got 5") !=
        std::string::npos);
  CHECK(error_of(with("[100.25,200.5]", "[100.25]")).find("views[1].corners_px[0]: expected [u, v]") !=
        std::string::npos);
  CHECK(error_of(with("[100.25,200.5]", "[1300,200.5]")).find("views[1].corners_px[0]: outside the 1280 x 1024") !=
        std::string::npos);
  // A view needs one image source and one board pose source.
  CHECK(error_of(with(",\"image\":\"view_00.pgm\"", "")).find("views[0]: needs exactly one of \"image\"") !=
        std::string::npos);
  CHECK(error_of(with("\"image\":\"view_00.pgm\"", "\"image\":\"view_00.pgm\",\"corners_px\":[]"))
            .find("views[0]: needs exactly one") != std::string::npos);
  CHECK(error_of(with("\"T_base_board\"", "\"T_base_flangeX\"")).find("unknown key \"T_base_flangeX\"") !=
        std::string::npos);
  std::string no_mount = with("\"T_flange_board\":{\"a\":0.0,\"b\":0.0,\"c\":0.0,\"x\":-20.0,\"y\":-10.0,\"z\":10.0},", "");
  CHECK(error_of(no_mount).find("views[1].T_base_flange: a flange pose needs the session's \"T_flange_board\"") !=
        std::string::npos);
  CHECK(error_of(with("\"x\":480.0", "\"x\":\"480\"")).find("views[0].T_base_board.x: expected a number") !=
        std::string::npos);
}

TEST_CASE("simulated board views stay in the picture at the planned distances", "[calibration][camera]") {
  const sim::CameraModel cam = sim_cell_camera();
  const CheckerboardTarget board;
  BoardViewPlan plan;
  plan.views = 20;
  const auto poses = plan_board_views(cam, board, plan, 5);
  REQUIRE(poses.size() == 20);
  const Eigen::Vector3d half(100, 62.5, 0);
  for (const auto& T : poses) {
    const Eigen::Vector3d c_cam = cam.T_base_camera.inverse() * (T * half);
    CHECK(c_cam.z() >= plan.min_distance_mm - 1e-9);
    CHECK(c_cam.z() <= plan.max_distance_mm + 1e-9);
    // Board +z towards the camera, tilted within the plan.
    const double tilt = rad_to_deg(std::acos(-T.linear().col(2).dot(cam.T_base_camera.linear().col(2))));
    CHECK(tilt >= plan.min_tilt_deg - 1e-6);
    CHECK(tilt <= plan.max_tilt_deg + 1e-6);
    for (const double x : {-50.0, 250.0})
      for (const double y : {-50.0, 175.0}) {
        const auto p = sim::project(cam, T * Eigen::Vector3d(x, y, 0));
        REQUIRE(p.has_value());
        CHECK(p->x() > 20);
        CHECK(p->x() < 1260);
        CHECK(p->y() > 20);
        CHECK(p->y() < 1004);
      }
  }
  plan.min_distance_mm = 50;  // the board cannot fit the picture this close
  plan.max_distance_mm = 60;
  CHECK_THROWS_AS(plan_board_views(cam, board, plan, 5), ConfigError);
}
