// `pelletctl calibrate-camera-laser` by running the built binary: a simulated session (10 views,
// true mount 1.5 mm / 0.8 deg off config/sim-cell.yaml's, range noise 0.012 mm, the camera's
// plane error 0.01 deg / 0.02 mm) in, the true mount out within the bound of docs/calibration.md,
// mount.yaml and the report saying it, the configured mount's difference reported; exit codes
// as the other calibrate commands (3 bad / missing file, 1 refused and nothing written, 2 usage).
#include <catch2/catch.hpp>

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "core/calibration/camera_laser_session_json.h"
#include "core/geometry/kuka.h"
#include "tests/calibration/calibrate_cli_support.h"

using namespace pelletcell;
using namespace calibrate_cli;
namespace fs = std::filesystem;

namespace {

RunResult run(const std::string& args) { return run_pelletctl("calibrate-camera-laser", args); }

fs::path temp_dir() { return calibration_temp_dir("camera_laser_cli_tmp", false); }

}  // namespace

TEST_CASE("calibrate-camera-laser: simulated session to mount.yaml", "[cli][camera_laser]") {
  const auto dir = temp_dir();
  const auto session = dir / "session.json", out = dir / "mount.yaml", report = dir / "report.json";
  fs::remove(out);
  REQUIRE(run("--simulate " + session.string() + " --config " + kConfig +
              " --seed 2 --plane-error-deg 0.01 --plane-error-mm 0.02").exit_code == 0);
  const CameraLaserSession s = parse_camera_laser_session(read(session), session.string());
  REQUIRE(s.true_T_flange_sensor.has_value());
  REQUIRE(s.views.size() == 10);
  const Eigen::Isometry3d truth = to_isometry(*s.true_T_flange_sensor);

  const RunResult r = run("--input " + session.string() + " -o " + out.string() + " --config " + kConfig +
                          " --report " + report.string() + " --json");
  REQUIRE(r.exit_code == 0);
  const auto j = nlohmann::json::parse(r.out);
  INFO(j.dump(1));
  CHECK(j["views_used"].get<int>() == 10);
  CHECK(j["views"].size() == 10);
  CHECK(j["truth_error"]["mm"].get<double>() < 1.5);
  CHECK(j["truth_error"]["deg"].get<double>() < 0.4);
  CHECK(j["rms_mm"].get<double>() < 0.1);
  // The configured (nominal) mount is 1.5 mm / 0.8 deg from the truth; the fit says so.
  const double diff_deg = j["configured"]["difference_deg"].get<double>();
  CHECK(std::abs(diff_deg - 0.8) < j["truth_error"]["deg"].get<double>() + 1e-6);
  CHECK(nlohmann::json::parse(read(report)) == j);

  const YAML::Node m = YAML::LoadFile(out.string())["scanner"]["T_flange_sensor"];
  const KukaFrame written{m["x"].as<double>(), m["y"].as<double>(), m["z"].as<double>(),
                          m["a"].as<double>(), m["b"].as<double>(), m["c"].as<double>()};
  CHECK(std::abs(written.x_mm - j["T_flange_sensor"]["x"].get<double>()) < 1e-4);
  CHECK(std::abs(written.b_deg - j["T_flange_sensor"]["b"].get<double>()) < 1e-5);
  CHECK(translation_distance_mm(to_isometry(written), truth) < j["truth_error"]["mm"].get<double>() + 1e-3);

  // Every third view held out: the fitted mount puts their laser points on their boards to the
  // noise and plane error (0.02-0.04 mm measured over 5 seeds), the configured one, 1.5 mm /
  // 0.8 deg off, by ~1 mm.
  const RunResult h = run("--input " + session.string() + " -o " + out.string() + " --config " + kConfig +
                          " --holdout 3 --json");
  REQUIRE(h.exit_code == 0);
  const auto jh = nlohmann::json::parse(h.out);
  INFO(jh.dump(1));
  CHECK(jh["views_used"].get<int>() == 7);
  CHECK(jh["holdout"]["views"].get<int>() == 3);
  CHECK(jh["holdout"]["rms_mm"].get<double>() < 0.1);
  CHECK(jh["holdout"]["configured_rms_mm"].get<double>() > 0.3);
  CHECK(jh["truth_error"]["mm"].get<double>() < 1.5);
}

TEST_CASE("calibrate-camera-laser: refusals, bad input and usage errors", "[cli][camera_laser]") {
  const auto dir = temp_dir();
  const auto out = dir / "refused.yaml";
  fs::remove(out);
  CHECK(run("--input " + (dir / "missing.json").string() + " -o " + out.string()).exit_code == 3);
  std::ofstream(dir / "bad.json") << R"({"format": "pelletcell-camera-laser-calibration", "version": 1})";
  CHECK(run("--input " + (dir / "bad.json").string() + " -o " + out.string()).exit_code == 3);
  const auto four = dir / "four.json", six = dir / "six.json", thin = dir / "thin.json";
  REQUIRE(run("--simulate " + four.string() + " --config " + kConfig + " --views 4").exit_code == 0);
  CHECK(run("--input " + four.string() + " -o " + out.string()).exit_code == 1);
  // Six views, two of them with 3 points left: four usable, refused.
  REQUIRE(run("--simulate " + six.string() + " --config " + kConfig + " --views 6").exit_code == 0);
  CameraLaserSession s = parse_camera_laser_session(read(six), six.string());
  s.views[1].p_sensor_mm.resize(3);
  s.views[4].p_sensor_mm.resize(3);
  write(thin, format_camera_laser_session(s));
  CHECK(run("--input " + thin.string() + " -o " + out.string()).exit_code == 1);
  CHECK_FALSE(fs::exists(out));
  // Only one short view: five left, accepted, the short one named.
  s = parse_camera_laser_session(read(six), six.string());
  s.views[1].p_sensor_mm.resize(3);
  write(thin, format_camera_laser_session(s));
  const RunResult ok = run("--input " + thin.string() + " -o " + out.string() + " --json");
  REQUIRE(ok.exit_code == 0);
  const auto j = nlohmann::json::parse(ok.out);
  CHECK(j["views_used"].get<int>() == 5);
  REQUIRE(j["views_rejected"].size() == 1);
  CHECK(j["views_rejected"][0]["index"].get<int>() == 1);
  CHECK(run("--input " + thin.string()).exit_code == 2);  // no -o
  CHECK(run("--input " + thin.string() + " -o " + out.string() + " --views 5").exit_code == 2);
  CHECK(run("--input " + thin.string() + " -o " + out.string() + " --max-rms -1").exit_code == 2);
  CHECK(run("--input " + thin.string() + " -o " + out.string() + " --holdout 1").exit_code == 2);
  CHECK(run("--simulate " + thin.string() + " -o " + out.string()).exit_code == 2);
  CHECK(run("--simulate " + thin.string() + " --noise -1").exit_code == 2);
}
