// `pelletctl calibrate-scanner` by running the built binary: a simulated session in, the true
// mount out (within the bound of docs/calibration.md), a mount.yaml that says it, exit codes.
#include <catch2/catch.hpp>

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "core/calibration/sphere_session_json.h"
#include "core/geometry/kuka.h"
#include "tests/calibration/calibrate_cli_support.h"

using namespace pelletcell;
using namespace calibrate_cli;

namespace {

RunResult run(const std::string& args) { return run_pelletctl("calibrate-scanner", args); }

std::filesystem::path temp_dir() { return calibration_temp_dir("cli_tmp", false); }

}  // namespace

TEST_CASE("calibrate-scanner: simulated session to mount.yaml", "[cli]") {
  const auto dir = temp_dir();
  const auto session = dir / "session.json";
  const auto mount = dir / "mount.yaml";
  std::filesystem::remove(mount);
  REQUIRE(run("--simulate " + session.string() + " --seed 3").exit_code == 0);
  const SphereSession s = parse_sphere_session(read(session), session.string());
  REQUIRE(s.true_T_flange_sensor.has_value());
  CHECK(s.profiles.size() == 65);

  const RunResult r = run("--input " + session.string() + " -o " + mount.string() + " --holdout 3 --json");
  REQUIRE(r.exit_code == 0);
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j["truth_error"]["mm"].get<double>() < 0.01);
  CHECK(j["truth_error"]["deg"].get<double>() < 0.005);
  CHECK(j["holdout"]["rms_mm"].get<double>() < 0.015);
  CHECK(j["holdout"]["profiles"].get<int>() > 15);

  // mount.yaml carries the fitted mount in the cell file's shape, to 1e-4 mm / 1e-5 deg.
  const YAML::Node y = YAML::LoadFile(mount.string());
  const YAML::Node m = y["scanner"]["T_flange_sensor"];
  const KukaFrame written{m["x"].as<double>(), m["y"].as<double>(), m["z"].as<double>(),
                          m["a"].as<double>(), m["b"].as<double>(), m["c"].as<double>()};
  const Eigen::Isometry3d truth = to_isometry(*s.true_T_flange_sensor);
  CHECK(translation_distance_mm(to_isometry(written), truth) < 0.01);
  CHECK(rotation_distance_deg(to_isometry(written), truth) < 0.005);
  CHECK(std::abs(written.x_mm - j["T_flange_sensor"]["x"].get<double>()) < 1e-4);
}

TEST_CASE("calibrate-scanner: bad input, refusals and usage errors", "[cli]") {
  const auto dir = temp_dir();
  const auto bad = dir / "bad.json";
  std::ofstream(bad) << "{\"format\": \"pelletcell-sphere-calibration\", \"version\": 1}";
  CHECK(run("--input " + bad.string() + " -o " + (dir / "x.yaml").string()).exit_code == 3);
  CHECK(run("--input " + (dir / "missing.json").string() + " -o " + (dir / "x.yaml").string()).exit_code == 3);
  // Only one station: the mount is not constrained; refused, nothing written.
  const auto one = dir / "one.json";
  REQUIRE(run("--simulate " + one.string() + " --stations-per-ring 1").exit_code == 0);
  SphereSession s = parse_sphere_session(read(one), one.string());
  std::vector<SphereProfile> first;
  for (std::size_t i = 0; i < s.profiles.size(); ++i)
    if (s.station_of_profile[i] == 1) first.push_back(s.profiles[i]);
  s.profiles = first;
  s.station_of_profile.assign(first.size(), 1);
  std::ofstream(one) << format_sphere_session(s);
  const auto out = dir / "refused.yaml";
  std::filesystem::remove(out);
  CHECK(run("--input " + one.string() + " -o " + out.string()).exit_code == 1);
  CHECK_FALSE(std::filesystem::exists(out));
  CHECK(run("--input " + one.string()).exit_code == 2);  // no -o
  CHECK(run("--input " + one.string() + " -o " + out.string() + " --holdout 1").exit_code == 2);
  CHECK(run("--simulate " + one.string() + " -o " + out.string()).exit_code == 2);
}
