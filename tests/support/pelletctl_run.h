#pragma once
// Running the built pelletctl as a user would, for the command-line suites (detect, calibrate-*):
// its exit code and stdout (the command's result; logs go to stderr, which is dropped: the exit
// code and the result are the contract). Needs Catch2 (a pipe that cannot open fails the test).
#include <catch2/catch.hpp>

#include <cstdio>
#include <string>
#include <sys/wait.h>

namespace test_support {

inline const std::string kPelletctl = std::string(PELLETCELL_BINARY_DIR) + "/tools/pelletctl/pelletctl";

struct PelletctlRun {
  int exit_code = -1;  // -1 when it did not exit (killed by a signal)
  std::string out;
};

// args: the subcommand and its arguments, as on a shell command line.
inline PelletctlRun run_pelletctl(const std::string& args) {
  const std::string cmd = kPelletctl + " " + args + " 2>/dev/null";
  PelletctlRun r;
  FILE* pipe = popen(cmd.c_str(), "r");
  REQUIRE(pipe != nullptr);
  char buf[4096];
  std::size_t n;
  while ((n = fread(buf, 1, sizeof buf, pipe)) > 0) r.out.append(buf, n);
  const int status = pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

}  // namespace test_support
