// The `pelletctl detect` contract, by running the built binary: JSON schema, units, exit codes.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "core/cloud/cloud_io.h"
#include "tests/detection/scene_helpers.h"
#include "tests/support/pelletctl_run.h"

using namespace pelletcell;
using namespace pelletcell::test;

namespace {

using test_support::kPelletctl;

test_support::PelletctlRun run(const std::string& args) { return test_support::run_pelletctl(args); }

std::filesystem::path temp_dir() {
  const auto dir = std::filesystem::path(PELLETCELL_BINARY_DIR) / "tests" / "detection" / "cli_tmp";
  std::filesystem::create_directories(dir);
  return dir;
}

// The sim cell's bin (config/sim-cell.yaml): the default config applies without --config.
BinSpec sim_bin() {
  BinSpec b;
  b.x_min_mm = 440, b.x_max_mm = 560, b.y_min_mm = -40, b.y_max_mm = 40;
  b.floor_z_mm = 100, b.wall_height_mm = 60;
  return b;
}

std::string bin_flag(const BinSpec& b) {
  return "--bin " + std::to_string(b.x_min_mm) + "," + std::to_string(b.y_min_mm) + "," +
         std::to_string(b.x_max_mm) + "," + std::to_string(b.y_max_mm) + "," + std::to_string(b.floor_z_mm);
}

}  // namespace

TEST_CASE("detect --json: schema, units and truth on a two-pellet scene", "[cli]") {
  REQUIRE(std::filesystem::exists(kPelletctl));
  const BinSpec bin = sim_bin();
  const Cylinder standing = on_floor(480, -10, 0, 0, bin);
  const Cylinder lying = on_floor(520, 15, 90, 20, bin);
  const auto path = temp_dir() / "two.ply";
  write_cloud(path.string(), render_top_view({standing, lying}, scan_params(bin)));

  const auto r = run("detect --cloud " + path.string() + " --json");
  REQUIRE(r.exit_code == 0);
  const auto j = nlohmann::json::parse(r.out);  // stdout is exactly one JSON object
  REQUIRE(j.at("method") == "model");
  REQUIRE(j.at("timing_ms").at("total").is_number());
  const auto& pellets = j.at("pellets");
  REQUIRE(pellets.size() == 2);
  int found = 0;
  for (const auto& p : pellets) {
    const Eigen::Vector3d c(p.at("center")[0], p.at("center")[1], p.at("center")[2]);
    const Eigen::Vector3d a(p.at("axis")[0], p.at("axis")[1], p.at("axis")[2]);
    CHECK(a.norm() == Approx(1).margin(1e-5));
    CHECK(a.z() >= 0);
    const Cylinder& truth = (c - standing.center_mm).norm() < (c - lying.center_mm).norm() ? standing : lying;
    CHECK((c - truth.center_mm).norm() < 0.2);  // mm, base frame
    CHECK(p.at("class") == (&truth == &standing ? "standing" : "lying"));
    const Eigen::Vector3d pick(p.at("pick_point")[0], p.at("pick_point")[1], p.at("pick_point")[2]);
    CHECK(std::abs(surface_distance(truth, pick)) < 0.2);
    CHECK(pick.z() == Approx(truth.center_mm.z() + (&truth == &standing ? 8 : 6)).margin(0.2));
    const Eigen::Vector3d approach(p.at("approach")[0], p.at("approach")[1], p.at("approach")[2]);
    CHECK(approach.z() > 0.99);
    CHECK(p.at("exposed").get<double>() > 0.9);
    CHECK(p.at("pickable") == true);
    CHECK(p.at("reason") == "");
    CHECK(p.at("score").is_number());
    ++found;
  }
  CHECK(found == 2);
  CHECK(j.at("pick_order").size() == 2);
  CHECK(j.at("batch").size() == 2);  // far apart: both from one scan
}

TEST_CASE("detect: an empty bin is success with no pellets", "[cli]") {
  const BinSpec bin = sim_bin();
  const auto path = temp_dir() / "empty.pcd";
  write_cloud(path.string(), render_top_view({}, scan_params(bin)));
  const auto r = run("detect --cloud " + path.string() + " --json");
  REQUIRE(r.exit_code == 0);
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j.at("pellets").empty());
  CHECK(j.at("batch").empty());
}

TEST_CASE("detect: flags override the config (size, bin, method)", "[cli]") {
  BinSpec bin = sim_bin();
  bin.x_min_mm = 0, bin.x_max_mm = 60, bin.y_min_mm = 0, bin.y_max_mm = 50, bin.floor_z_mm = 10;
  const Cylinder small = on_floor(30, 25, 0, 0, bin, 8, 10);
  const auto path = temp_dir() / "small.csv";
  write_cloud(path.string(), render_top_view({small}, scan_params(bin, 8, 10)));
  const auto r = run("detect --cloud " + path.string() + " --diameter 8 --length 10 " + bin_flag(bin) +
                     " --cup-diameter 5 --method model --json");
  REQUIRE(r.exit_code == 0);
  const auto j = nlohmann::json::parse(r.out);
  REQUIRE(j.at("pellets").size() == 1);
  const auto& c = j.at("pellets")[0].at("center");
  CHECK(Eigen::Vector3d(c[0], c[1], c[2]).isApprox(small.center_mm, 0.01));
  CHECK(j.at("pellets")[0].at("pickable") == true);
}

TEST_CASE("detect: bad input gives a clear non-zero exit", "[cli]") {
  const auto dir = temp_dir();
  {
    std::ofstream bad(dir / "bad.csv");
    bad << "1,2,3\n4,five,6\n";
  }
  CHECK(run("detect --cloud " + (dir / "missing.ply").string() + " --json").exit_code == 3);
  CHECK(run("detect --cloud " + (dir / "bad.csv").string() + " --json").exit_code == 3);
  const BinSpec bin = sim_bin();
  const auto ok = dir / "ok.ply";
  write_cloud(ok.string(), render_top_view({}, scan_params(bin)));
  CHECK(run("detect --cloud " + ok.string() + " --diameter -12 --json").exit_code == 2);
  CHECK(run("detect --cloud " + ok.string() + " --length 0 --json").exit_code == 2);
  CHECK(run("detect --cloud " + ok.string() + " --bin 10,0,5,50,0 --json").exit_code == 2);
  CHECK(run("detect --cloud " + ok.string() + " --bin 1,2,3 --json").exit_code == 2);
  CHECK(run("detect --cloud " + ok.string() + " --cup-diameter -1 --json").exit_code == 2);
  CHECK(run("detect --cloud " + ok.string() + " --method magic --json").exit_code == 2);
  CHECK(run("detect --json").exit_code == 2);
  CHECK(run("detect --cloud " + ok.string() + " --config " + (dir / "nope.yaml").string() + " --json").exit_code == 3);
  CHECK(run("detect --cloud " + ok.string() + " --json").out.find("pellets") != std::string::npos);
}
