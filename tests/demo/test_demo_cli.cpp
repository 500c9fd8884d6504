// pelletctl demo's refusals, before any child is started: bad arguments exit 2, a bad config 3,
// each with a message that names the problem.
#include <sys/wait.h>

#include <catch2/catch.hpp>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace fs = std::filesystem;

namespace {

struct Run {
  int exit_code = -1;
  std::string output;
};

// Per process: suites of other build directories run on the same machine at the same time.
fs::path scratch(const std::string& name) {
  return fs::temp_directory_path() / ("pelletcell_demo_cli_" + std::to_string(::getpid()) + "_" + name);
}

Run demo(const std::string& arguments) {
  const fs::path console = fs::temp_directory_path() / ("pelletcell_demo_cli_" + std::to_string(::getpid()) + ".out");
  const std::string command = std::string(PELLETCELL_BINARY_DIR) + "/tools/pelletctl/pelletctl demo " + arguments +
                              " > " + console.string() + " 2>&1";
  const int status = std::system(command.c_str());
  std::ifstream in(console);
  std::stringstream text;
  text << in.rdbuf();
  fs::remove(console);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, text.str()};
}

}  // namespace

TEST_CASE("demo cli: bad arguments are usage errors") {
  const fs::path out = scratch("out");
  for (const std::string& args : {std::string("--pellets 0"), std::string("--pellets many"), std::string("--seed -1"),
                                  std::string("--colour red"), std::string("extra"), std::string("--timeout -5")}) {
    INFO(args);
    const Run r = demo(args + " --out " + out.string());
    CHECK(r.exit_code == 2);
    CHECK_FALSE(r.output.empty());
  }
  const Run long_out = demo("--out " + (out / std::string(120, 'x')).string());
  CHECK(long_out.exit_code == 2);
  CHECK(long_out.output.find("Unix socket") != std::string::npos);
  fs::remove_all(out);
}

TEST_CASE("demo cli: a missing or invalid config exits 3 naming the file") {
  const fs::path out = scratch("out");
  const Run missing = demo("--config /nonexistent/cell.yaml --out " + out.string());
  CHECK(missing.exit_code == 3);
  CHECK(missing.output.find("/nonexistent/cell.yaml") != std::string::npos);

  const fs::path bad = scratch("bad.yaml");
  std::ofstream(bad) << "pellet: {diameter: 12}\n";
  const Run invalid = demo("--config " + bad.string() + " --out " + out.string());
  CHECK(invalid.exit_code == 3);
  CHECK(invalid.output.find(bad.filename().string()) != std::string::npos);
  fs::remove(bad);
  fs::remove_all(out);
}
