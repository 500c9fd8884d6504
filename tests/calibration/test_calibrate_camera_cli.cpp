// `pelletctl calibrate-camera` by running the built binary: a session simulated by the camera
// renderer (config/sim-cell.yaml's camera: fx = fy = 1400, cx 640, cy 512, T_base_camera
// (500, 0, 900, 0, 0, 180)) in, the renderer's intrinsics and pose out within the bounds of
// docs/calibration.md, camera.yaml and the report saying the same; bad input refused with the
// exit codes of calibrate-scanner (3 bad / missing file, 1 refused and nothing written, 2 usage).
#include <catch2/catch.hpp>

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "core/calibration/camera_session_json.h"
#include "core/geometry/kuka.h"
#include "tests/calibration/calibrate_cli_support.h"

using namespace pelletcell;
using namespace calibrate_cli;
namespace fs = std::filesystem;

namespace {

RunResult run(const std::string& args) { return run_pelletctl("calibrate-camera", args); }

fs::path temp_dir(const std::string& name) {
  return calibration_temp_dir("camera_cli_tmp/" + name, true);
}

// A grey picture with no board in it.
void write_blank_pgm(const fs::path& p, int w, int h) {
  std::ofstream out(p, std::ios::binary);
  out << "P5\n" << w << " " << h << "\n255\n" << std::string(static_cast<std::size_t>(w) * h, '\x46');
}

}  // namespace

TEST_CASE("calibrate-camera: simulated images to camera.yaml and the report", "[cli][camera]") {
  const auto dir = temp_dir("images");
  REQUIRE(run("--simulate " + dir.string() + " --config " + kConfig + " --views 10 --seed 4").exit_code == 0);
  const auto session = dir / "session.json";
  const CameraSession s = parse_camera_session(read(session), session.string());
  REQUIRE(s.views.size() == 10);
  REQUIRE(s.truth.has_value());
  CHECK(fs::exists(dir / "view_09.pgm"));

  const auto yaml_path = dir / "camera.yaml", report_path = dir / "report.json";
  const RunResult r = run("--input " + session.string() + " -o " + yaml_path.string() + " --report " +
                          report_path.string() + " --json");
  REQUIRE(r.exit_code == 0);
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j == nlohmann::json::parse(read(report_path)));
  INFO(j.dump(1));
  CHECK(j["views_used"].get<int>() == 10);
  CHECK(j["views"].size() == 10);
  CHECK(j["views_rejected"].empty());
  CHECK(j["rms_px"].get<double>() < 0.2);
  for (const auto& v : j["views"]) CHECK(v["rms_px"].get<double>() < 0.3);
  // The bounds of the library test: each intrinsic within 4 sigma (or 0.5 px) of the renderer's;
  // the pose within 4x the error the intrinsics' sigma implies (d * sigma_f / f along the axis
  // at d ~ 550 mm, sigma_c / f rad in rotation).
  const auto& sig = j["sigma_px"];
  const auto& e = j["truth_error"];
  CHECK(std::abs(e["fx_px"].get<double>()) < std::max(4 * sig["fx"].get<double>(), 0.5));
  CHECK(std::abs(e["fy_px"].get<double>()) < std::max(4 * sig["fy"].get<double>(), 0.5));
  CHECK(std::abs(e["cx_px"].get<double>()) < std::max(4 * sig["cx"].get<double>(), 0.5));
  CHECK(std::abs(e["cy_px"].get<double>()) < std::max(4 * sig["cy"].get<double>(), 0.5));
  const double sigma_f = std::max(sig["fx"].get<double>(), sig["fy"].get<double>());
  const double sigma_c = std::max(sig["cx"].get<double>(), sig["cy"].get<double>());
  CHECK(e["mm"].get<double>() < 4 * 550 * sigma_f / 1400 + 0.05);
  CHECK(e["deg"].get<double>() < rad_to_deg(4 * sigma_c / 1400));
  // The sigma are not vacuous: a focal length sigma above 5 px would make the bounds meaningless.
  CHECK(sigma_f < 5);

  // camera.yaml carries the cell file's keys with the report's values.
  const YAML::Node y = YAML::LoadFile(yaml_path.string())["camera"];
  CHECK(std::abs(y["fx_px"].as<double>() - j["fx_px"].get<double>()) < 1e-3);
  CHECK(std::abs(y["cy_px"].as<double>() - j["cy_px"].get<double>()) < 1e-3);
  const YAML::Node t = y["T_base_camera"];
  const KukaFrame written{t["x"].as<double>(), t["y"].as<double>(), t["z"].as<double>(),
                          t["a"].as<double>(), t["b"].as<double>(), t["c"].as<double>()};
  const Eigen::Isometry3d truth = to_isometry(s.truth->T_base_camera);
  CHECK(translation_distance_mm(to_isometry(written), truth) < e["mm"].get<double>() + 1e-3);
  CHECK(rotation_distance_deg(to_isometry(written), truth) < e["deg"].get<double>() + 1e-4);
}

TEST_CASE("calibrate-camera: a view without the board is left out, too few views refused", "[cli][camera]") {
  const auto dir = temp_dir("rejected");
  REQUIRE(run("--simulate " + dir.string() + " --config " + kConfig +
              " --views 6 --seed 2 --corners-noise 0.05").exit_code == 0);
  CameraSession s = parse_camera_session(read(dir / "session.json"), "session.json");
  REQUIRE(s.views.size() == 6);
  REQUIRE(s.views[0].image.empty());
  // View 5 becomes an image in which no board can be found.
  write_blank_pgm(dir / "blank.pgm", s.width_px, s.height_px);
  s.views[5].corners_px.clear();
  s.views[5].image = "blank.pgm";
  write(dir / "session.json", format_camera_session(s));
  const RunResult r = run("--input " + (dir / "session.json").string() + " -o " + (dir / "c.yaml").string() + " --json");
  REQUIRE(r.exit_code == 0);
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j["views_used"].get<int>() == 5);
  REQUIRE(j["views_rejected"].size() == 1);
  CHECK(j["views_rejected"][0]["index"].get<int>() == 5);
  CHECK(j["views_rejected"][0]["reason"].get<std::string>() == "board not found");
  // Corners with 0.05 px noise: the intrinsics within 2 px of the truth.
  CHECK(std::abs(j["truth_error"]["fx_px"].get<double>()) < 2);

  // One more view without the board: 4 usable of 6, refused, nothing written.
  s.views[4].corners_px.clear();
  s.views[4].image = "blank.pgm";
  write(dir / "session.json", format_camera_session(s));
  const auto out = dir / "refused.yaml";
  CHECK(run("--input " + (dir / "session.json").string() + " -o " + out.string()).exit_code == 1);
  CHECK_FALSE(fs::exists(out));
  // --min-views 4 accepts the same session.
  CHECK(run("--input " + (dir / "session.json").string() + " -o " + out.string() + " --min-views 4").exit_code == 0);
  CHECK(fs::exists(out));
}

TEST_CASE("calibrate-camera --hand-eye: the board's place on the flange estimated", "[cli][camera][hand_eye]") {
  // The board truly sits 5 mm / 3 deg off the T_flange_board the file gives: taken from the file
  // the camera pose is tens of mm off; the hand-eye finds both. Corners with 0.1 px noise (the
  // renderer's corner error is ~0.06 px; corners keep the suite fast).
  const auto dir = temp_dir("hand_eye");
  REQUIRE(run("--simulate " + dir.string() + " --config " + kConfig +
              " --views 12 --seed 3 --corners-noise 0.1 --board-offset-mm 5 --board-offset-deg 3").exit_code == 0);
  const auto session = dir / "session.json";
  const CameraSession s = parse_camera_session(read(session), session.string());
  REQUIRE(s.truth->T_flange_board.has_value());
  const Eigen::Isometry3d true_board = to_isometry(*s.truth->T_flange_board);
  CHECK(translation_distance_mm(true_board, to_isometry(*s.T_flange_board)) == Approx(5.0));

  const RunResult plain = run("--input " + session.string() + " -o " + (dir / "plain.yaml").string() + " --json");
  REQUIRE(plain.exit_code == 0);
  CHECK(nlohmann::json::parse(plain.out)["truth_error"]["mm"].get<double>() > 5);

  const auto out = dir / "camera.yaml";
  const RunResult r = run("--input " + session.string() + " -o " + out.string() + " --hand-eye --json");
  REQUIRE(r.exit_code == 0);
  const auto j = nlohmann::json::parse(r.out);
  INFO(j.dump(1));
  // Bounds of the library test (camera 1.5 mm / 0.2 deg, board 1 mm / 0.2 deg); the camera's
  // error here also holds the intrinsics' (fx ~1.5 px off moves it along the view axis).
  CHECK(j["truth_error"]["mm"].get<double>() < 1.5);
  CHECK(j["truth_error"]["deg"].get<double>() < 0.2);
  CHECK(j["truth_error"]["board_mm"].get<double>() < 1.0);
  CHECK(j["truth_error"]["board_deg"].get<double>() < 0.2);
  CHECK(j["hand_eye"]["rms_mm"].get<double>() < 0.5);
  CHECK(j["hand_eye"]["pose_rms_mm"].size() == 12);
  // Each view's board pose as the camera saw it is in the report (a camera-laser session takes
  // it): against the truth through the true flange pose and board, to the camera's error.
  for (const auto& v : j["views"]) {
    const auto& f = v["T_camera_board"];
    const KukaFrame seen{f["x"].get<double>(), f["y"].get<double>(), f["z"].get<double>(),
                         f["a"].get<double>(), f["b"].get<double>(), f["c"].get<double>()};
    const Eigen::Isometry3d truth_seen = to_isometry(s.truth->T_base_camera).inverse() *
                                         to_isometry(*s.views[v["index"].get<std::size_t>()].T_base_flange) * true_board;
    CHECK(translation_distance_mm(to_isometry(seen), truth_seen) < 3.0);
    CHECK(rotation_distance_deg(to_isometry(seen), truth_seen) < 0.3);
  }
  // The file's T_flange_board is reported against: 5 mm / 3 deg away, to the fit's error.
  CHECK(std::abs(j["hand_eye"]["session_T_flange_board_difference"]["mm"].get<double>() - 5) < 1.0);
  CHECK(std::abs(j["hand_eye"]["session_T_flange_board_difference"]["deg"].get<double>() - 3) < 0.2);
  const YAML::Node t = YAML::LoadFile(out.string())["camera"]["T_base_camera"];
  CHECK(std::abs(t["x"].as<double>() - j["T_base_camera"]["x"].get<double>()) < 1e-3);
  CHECK(std::abs(t["x"].as<double>() - j["hand_eye"]["T_base_camera"]["x"].get<double>()) < 1e-3);

  // A flange pose that belongs to another view: refused, nothing written.
  CameraSession swapped = s;
  std::swap(swapped.views[2].T_base_flange, swapped.views[7].T_base_flange);
  write(dir / "swapped.json", format_camera_session(swapped));
  const auto refused = dir / "refused.yaml";
  CHECK(run("--input " + (dir / "swapped.json").string() + " -o " + refused.string() + " --hand-eye").exit_code == 1);
  CHECK_FALSE(fs::exists(refused));
  // A view with its board pose instead of the flange's: --hand-eye cannot use it (bad input).
  CameraSession given = s;
  given.views[1].T_base_board = KukaFrame{500, 0, 300, 0, 0, 0};
  given.views[1].T_base_flange.reset();
  write(dir / "given.json", format_camera_session(given));
  CHECK(run("--input " + (dir / "given.json").string() + " -o " + refused.string() + " --hand-eye").exit_code == 3);
  CHECK(run("--simulate " + dir.string() + " --hand-eye").exit_code == 2);
  CHECK(run("--simulate " + dir.string() + " --board-offset-mm -1").exit_code == 2);
  CHECK(run("--input " + session.string() + " -o " + refused.string() + " --board-offset-mm 1").exit_code == 2);
  CHECK_FALSE(fs::exists(refused));
}

TEST_CASE("calibrate-camera: bad input and usage errors", "[cli][camera]") {
  const auto dir = temp_dir("bad");
  const auto out = dir / "c.yaml";
  CHECK(run("--input " + (dir / "missing.json").string() + " -o " + out.string()).exit_code == 3);
  write(dir / "bad.json", "{\"format\": \"pelletcell-camera-calibration\", \"version\": 1}");
  CHECK(run("--input " + (dir / "bad.json").string() + " -o " + out.string()).exit_code == 3);
  write(dir / "broken.json", "{\"format\": ");
  CHECK(run("--input " + (dir / "broken.json").string() + " -o " + out.string()).exit_code == 3);

  REQUIRE(run("--simulate " + dir.string() + " --config " + kConfig + " --views 5 --corners-noise 0").exit_code == 0);
  CameraSession s = parse_camera_session(read(dir / "session.json"), "session.json");
  // An image file that does not exist, and one of the wrong size.
  s.views[0].corners_px.clear();
  s.views[0].image = "nowhere.pgm";
  write(dir / "s1.json", format_camera_session(s));
  CHECK(run("--input " + (dir / "s1.json").string() + " -o " + out.string()).exit_code == 3);
  write_blank_pgm(dir / "small.pgm", 64, 48);
  s.views[0].image = "small.pgm";
  write(dir / "s2.json", format_camera_session(s));
  CHECK(run("--input " + (dir / "s2.json").string() + " -o " + out.string()).exit_code == 3);
  CHECK_FALSE(fs::exists(out));

  CHECK(run("--input " + (dir / "session.json").string()).exit_code == 2);  // no -o
  CHECK(run("--input " + (dir / "session.json").string() + " -o " + out.string() + " --views 3").exit_code == 2);
  CHECK(run("--simulate " + dir.string() + " -o " + out.string()).exit_code == 2);
  CHECK(run("--simulate " + dir.string() + " --views 0").exit_code == 2);
  CHECK(run("--input " + (dir / "session.json").string() + " -o " + out.string() + " --min-views 2").exit_code == 2);
}
