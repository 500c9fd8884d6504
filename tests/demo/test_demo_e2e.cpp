// The must-show run (issue 6): a 10-pellet bin emptied end to end by the built `pelletctl demo`
// through the real processes: pelletcell-sim serving RSI, Modbus and the profile stream, and
// pelletcelld with its real drivers. Asserts the exit code, the report's counts and that the
// daemon's counts equal the simulator's truth, and that the run directory keeps its artifacts.
#include <sys/wait.h>

#include <catch2/catch.hpp>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <numeric>
#include <sstream>

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string read_text(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace

TEST_CASE("demo: a 10-pellet bin emptied end to end through pelletcell-sim and pelletcelld") {
  const fs::path out = fs::temp_directory_path() / ("pelletcell_demo_e2e_" + std::to_string(::getpid()));
  fs::remove_all(out);
  const std::string pelletctl = std::string(PELLETCELL_BINARY_DIR) + "/tools/pelletctl/pelletctl";
  const std::string config = std::string(PELLETCELL_SOURCE_DIR) + "/config/sim-cell.yaml";
  const fs::path console = fs::temp_directory_path() / ("pelletcell_demo_e2e_" + std::to_string(::getpid()) + ".out");
  const std::string command = pelletctl + " demo --config " + config + " --pellets 10 --seed 3 --out " +
                              out.string() + " > " + console.string() + " 2>&1";
  const int status = std::system(command.c_str());
  const std::string printed = read_text(console);
  {
    // Logs once, on the first failure: the demo's console (with its report), then the children's.
    INFO(printed);
    INFO("sim.log:\n" << read_text(out / "sim.log").substr(0, 3000));
    INFO("daemon.log (tail):\n" << [&] {
      const std::string log = read_text(out / "daemon.log");
      return log.size() > 3000 ? log.substr(log.size() - 3000) : log;
    }());
    REQUIRE(WIFEXITED(status));
    REQUIRE(WEXITSTATUS(status) == 0);
  }

  REQUIRE(fs::exists(out / "report.json"));
  REQUIRE(fs::exists(out / "truth.json"));
  const json report = json::parse(read_text(out / "report.json"));
  const json truth = json::parse(read_text(out / "truth.json"));
  CHECK_FALSE(report.contains("errors"));
  CHECK(report.at("pellets_in_bin") == 10);
  CHECK(report.at("inserted") == 10);
  CHECK(report.at("picks_attempted").get<int>() >= 10);
  const auto tubes = report.at("tubes").get<std::vector<int>>();
  CHECK(std::accumulate(tubes.begin(), tubes.end(), 0) == 10);

  // The simulator's world agrees pellet for pellet.
  CHECK(truth.at("pellets_initial") == 10);
  CHECK(truth.at("in_bin") == 0);
  CHECK(truth.at("held").is_null());
  CHECK(truth.at("lost").empty());
  CHECK(truth.at("events").at("inserted") == report.at("inserted"));
  std::vector<int> truth_tubes;
  for (const auto& t : truth.at("tubes")) truth_tubes.push_back(static_cast<int>(t.size()));
  CHECK(truth_tubes == tubes);

  // The run directory keeps a cloud and a picture per scan and the event log up to bin_empty.
  int pictures = 0, clouds = 0;
  for (const auto& entry : fs::directory_iterator(out)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("scan_", 0) != 0) continue;
    pictures += entry.path().extension() == ".png";
    clouds += entry.path().extension() == ".ply";
  }
  CHECK(pictures == report.at("scans").get<int>());
  CHECK(clouds == report.at("scans").get<int>());
  CHECK(read_text(out / "events.jsonl").find("\"to\":\"bin_empty\"") != std::string::npos);
  CHECK(printed.find("bin emptied") != std::string::npos);

  if (WIFEXITED(status) && WEXITSTATUS(status) == 0) fs::remove_all(out);
  fs::remove(console);
}
