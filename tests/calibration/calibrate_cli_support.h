#pragma once
// Scaffolding shared by the calibrate-* command-line suites (test_calibrate_cli,
// test_calibrate_camera_cli, test_calibrate_tcp_cli, test_calibrate_camera_laser_cli): they run
// the built pelletctl, as a user would (tests/support/pelletctl_run.h), and read and write their
// files in folders under the build tree.
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "tests/support/pelletctl_run.h"

namespace calibrate_cli {

using test_support::kPelletctl;
inline const std::string kConfig = std::string(PELLETCELL_SOURCE_DIR) + "/config/sim-cell.yaml";

using RunResult = test_support::PelletctlRun;

inline RunResult run_pelletctl(const std::string& command, const std::string& args) {
  return test_support::run_pelletctl(command + " " + args);
}

// <build>/tests/calibration/<relative>, created; emptied first when fresh.
inline std::filesystem::path calibration_temp_dir(const std::string& relative, bool fresh) {
  const auto dir = std::filesystem::path(PELLETCELL_BINARY_DIR) / "tests" / "calibration" / relative;
  if (fresh) std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

inline std::string read(const std::filesystem::path& p) {
  std::ifstream in(p);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

inline void write(const std::filesystem::path& p, const std::string& text) { std::ofstream(p) << text; }

}  // namespace calibrate_cli
