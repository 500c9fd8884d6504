// `pelletctl calibrate-tcp` by running the built binary: a simulated pivot session (true TCP 2 mm
// off config/sim-cell.yaml's gripper.T_flange_tcp, touch 0.02 mm, robot 0.03 mm / 0.01 deg) in,
// the true TCP out within 4 sigma, tcp.yaml in the cell file's shape, held-out poses predicted,
// exit codes as calibrate-scanner (3 bad / missing file, 1 refused and nothing written, 2 usage).
#include <catch2/catch.hpp>

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "core/calibration/tcp_session_json.h"
#include "core/geometry/kuka.h"
#include "tests/calibration/calibrate_cli_support.h"

using namespace pelletcell;
using namespace calibrate_cli;
namespace fs = std::filesystem;

namespace {

RunResult run(const std::string& args) { return run_pelletctl("calibrate-tcp", args); }

fs::path temp_dir() { return calibration_temp_dir("tcp_cli_tmp", false); }

}  // namespace

TEST_CASE("calibrate-tcp: simulated session to tcp.yaml", "[cli][tcp]") {
  const auto dir = temp_dir();
  const auto session = dir / "session.json", out = dir / "tcp.yaml";
  fs::remove(out);
  REQUIRE(run("--simulate " + session.string() + " --config " + kConfig +
              " --seed 3 --poses 12 --robot-error-mm 0.03 --robot-error-deg 0.01").exit_code == 0);
  const TcpSession s = parse_tcp_session(read(session), session.string());
  REQUIRE(s.true_T_flange_tcp.has_value());
  REQUIRE(s.T_base_flange.size() == 12);
  const Eigen::Vector3d truth = to_isometry(*s.true_T_flange_tcp).translation();
  CHECK((truth - to_isometry(*s.nominal_T_flange_tcp).translation()).norm() == Approx(2.0));

  const RunResult r = run("--input " + session.string() + " -o " + out.string() + " --config " + kConfig +
                          " --holdout 4 --json");
  REQUIRE(r.exit_code == 0);
  const auto j = nlohmann::json::parse(r.out);
  INFO(j.dump(1));
  CHECK(j["poses"].get<int>() == 9);
  CHECK(j["holdout"]["poses"].get<int>() == 3);
  const auto sig = j["sigma_mm"].get<std::vector<double>>();
  const double sigma = std::sqrt(sig[0] * sig[0] + sig[1] * sig[1] + sig[2] * sig[2]);
  CHECK(j["truth_error_mm"].get<double>() < 4 * sigma);
  CHECK(j["truth_error_mm"].get<double>() < 0.15);
  CHECK(sigma < 0.1);
  // Held-out poses: the fitted TCP lands on the point to the touch and robot noise.
  CHECK(j["holdout"]["rms_mm"].get<double>() < 0.15);

  // tcp.yaml: the fitted x y z, the config's a b c (not measured by a pivot).
  const YAML::Node t = YAML::LoadFile(out.string())["gripper"]["T_flange_tcp"];
  const Eigen::Vector3d written(t["x"].as<double>(), t["y"].as<double>(), t["z"].as<double>());
  CHECK((written - truth).norm() < j["truth_error_mm"].get<double>() + 1e-3);
  CHECK(t["a"].as<double>() == s.nominal_T_flange_tcp->a_deg);
  CHECK(t["c"].as<double>() == s.nominal_T_flange_tcp->c_deg);
}

TEST_CASE("calibrate-tcp: refusals, bad input and usage errors", "[cli][tcp]") {
  const auto dir = temp_dir();
  const auto out = dir / "refused.yaml";
  fs::remove(out);
  CHECK(run("--input " + (dir / "missing.json").string() + " -o " + out.string()).exit_code == 3);
  std::ofstream(dir / "bad.json") << R"({"format": "pelletcell-tcp-calibration", "version": 1})";
  CHECK(run("--input " + (dir / "bad.json").string() + " -o " + out.string()).exit_code == 3);
  // Orientations 2 deg apart: refused, nothing written; three poses: refused.
  const auto alike = dir / "alike.json", three = dir / "three.json";
  REQUIRE(run("--simulate " + alike.string() + " --config " + kConfig + " --tilt-deg 2").exit_code == 0);
  CHECK(run("--input " + alike.string() + " -o " + out.string()).exit_code == 1);
  REQUIRE(run("--simulate " + three.string() + " --config " + kConfig + " --poses 3").exit_code == 0);
  CHECK(run("--input " + three.string() + " -o " + out.string()).exit_code == 1);
  CHECK_FALSE(fs::exists(out));
  // A looser limit accepts the 2 deg set.
  CHECK(run("--input " + alike.string() + " -o " + out.string() + " --max-condition 200").exit_code == 0);
  CHECK(fs::exists(out));
  CHECK(run("--input " + alike.string()).exit_code == 2);  // no -o
  CHECK(run("--input " + alike.string() + " -o " + out.string() + " --holdout 1").exit_code == 2);
  CHECK(run("--input " + alike.string() + " -o " + out.string() + " --poses 5").exit_code == 2);
  CHECK(run("--simulate " + alike.string() + " -o " + out.string()).exit_code == 2);
  CHECK(run("--simulate " + alike.string() + " --tilt-deg 95").exit_code == 2);
}
