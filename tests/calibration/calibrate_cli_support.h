#pragma once
// Scaffolding shared by the calibrate-* command-line suites (test_calibrate_cli,
// test_calibrate_camera_cli, test_calibrate_tcp_cli): they run the built pelletctl, as a user
// would, and read and write their files in folders under the build tree.
#include <catch2/catch.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <sys/wait.h>

namespace calibrate_cli {

inline const std::string kPelletctl = std::string(PELLETCELL_BINARY_DIR) + "/tools/pelletctl/pelletctl";
inline const std::string kConfig = std::string(PELLETCELL_SOURCE_DIR) + "/config/sim-cell.yaml";

struct RunResult {
  int exit_code = -1;
  std::string out;  // stdout only: stderr is dropped (the exit code and the result are the contract)
};

inline RunResult run_pelletctl(const std::string& command, const std::string& args) {
  const std::string cmd = kPelletctl + " " + command + " " + args + " 2>/dev/null";
  RunResult r;
  FILE* pipe = popen(cmd.c_str(), "r");
  REQUIRE(pipe != nullptr);
  char buf[4096];
  std::size_t n;
  while ((n = fread(buf, 1, sizeof buf, pipe)) > 0) r.out.append(buf, n);
  const int status = pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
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
