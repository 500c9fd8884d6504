// The must-show run (issue 6): a 10-pellet bin emptied end to end by the built `pelletctl demo`
// through the real processes: pelletcell-sim serving RSI, Modbus and the profile stream, and
// pelletcelld with its real drivers. Asserts the exit code, the report's counts and that the
// daemon's counts equal the simulator's truth, and that the run directory keeps its artifacts
// (with a camera picture per scan).
#include <sys/wait.h>

#include <catch2/catch.hpp>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <numeric>
#include <optional>
#include <sstream>
#include <utility>

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string read_text(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// Width and height from a PNG's IHDR chunk (signature, length, "IHDR", then two big-endian u32);
// nullopt when the file is not a PNG. Enough to check the camera picture's size without a decoder.
std::optional<std::pair<int, int>> png_size(const fs::path& path) {
  const std::string bytes = read_text(path);
  if (bytes.size() < 24 || bytes.compare(0, 8, "\x89PNG\r\n\x1a\n") != 0 || bytes.compare(12, 4, "IHDR") != 0) {
    return std::nullopt;
  }
  const auto u32 = [&](std::size_t at) {
    int value = 0;
    for (std::size_t i = 0; i < 4; ++i) value = value * 256 + static_cast<unsigned char>(bytes[at + i]);
    return value;
  };
  return std::pair{u32(16), u32(20)};
}

// camera.<key> of the run's cell.yaml as the demo wrote it ("key: value" lines after "camera:").
int camera_setting(const std::string& yaml, const std::string& key) {
  const auto section = yaml.find("\ncamera:");
  const auto at = yaml.find(key + ": ", section);
  if (section == std::string::npos || at == std::string::npos) return -1;
  return std::stoi(yaml.substr(at + key.size() + 2));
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

  // The demo serves and reads the camera: one camera_NNN.png per scan, of the configured size.
  const std::string run_config = read_text(out / "cell.yaml");
  const int width = camera_setting(run_config, "width_px"), height = camera_setting(run_config, "height_px");
  CHECK(width > 0);
  CHECK(height > 0);
  int camera_pictures = 0;
  for (const auto& entry : fs::directory_iterator(out)) {
    camera_pictures += entry.path().filename().string().rfind("camera_", 0) == 0;
  }
  CHECK(camera_pictures == report.at("scans").get<int>());
  for (int scan = 0; scan < report.at("scans").get<int>(); ++scan) {
    char name[32];
    std::snprintf(name, sizeof name, "camera_%03d.png", scan);
    INFO(name);
    const auto size = png_size(out / name);
    REQUIRE(size.has_value());
    CHECK(size->first == width);
    CHECK(size->second == height);
  }
  CHECK(printed.find("camera pictures     " + std::to_string(camera_pictures) + " of ") != std::string::npos);
  CHECK(printed.find("bin emptied") != std::string::npos);

  if (WIFEXITED(status) && WEXITSTATUS(status) == 0) fs::remove_all(out);
  fs::remove(console);
}
