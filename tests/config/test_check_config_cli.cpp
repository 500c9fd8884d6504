// pelletctl check-config FILE, run as a user runs it before starting the daemon: exit 0 and one
// summary line for a valid file; exit 3 and every error with its key otherwise (never a crash);
// exit 2 for a wrong command line.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "tests/config/sim_cell_text.h"
#include "tests/support/command_run.h"

namespace fs = std::filesystem;
using namespace pelletcell;
using namespace pelletcell::test;
using Catch::Matchers::Contains;
using Catch::Matchers::StartsWith;
using test_support::Run;
using test_support::slurp;

namespace {

const std::string kPelletctl = PELLETCELL_BINARY_DIR "/tools/pelletctl/pelletctl";
const std::string kRealCell = PELLETCELL_SOURCE_DIR "/config/real-cell.example.yaml";

fs::path work_dir() {
  const fs::path dir = fs::temp_directory_path() / ("check-config-cli-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir;
}

Run check_config(const std::string& arguments) {
  const fs::path dir = work_dir();
  const std::string command =
      kPelletctl + " check-config " + arguments + " > " + (dir / "out").string() + " 2> " + (dir / "err").string();
  const int status = std::system(command.c_str());
  return Run{WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(dir / "out"), slurp(dir / "err")};
}

std::string write_file(const std::string& name, const std::string& text) {
  const fs::path path = work_dir() / name;
  std::ofstream(path, std::ios::binary) << text;
  return path.string();
}

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::size_t start = 0;
  for (std::size_t end; (end = text.find('\n', start)) != std::string::npos; start = end + 1)
    out.push_back(text.substr(start, end - start));
  if (start < text.size()) out.push_back(text.substr(start));
  return out;
}

}  // namespace

TEST_CASE("check-config: the shipped files are valid, one summary line each", "[cli][check]") {
  const Run sim = check_config(sim_cell_path());
  CHECK(sim.exit_code == 0);
  REQUIRE(lines(sim.out).size() == 1);
  CHECK_THAT(sim.out, StartsWith(sim_cell_path() + ": valid; scanner sim at 127.0.0.1, 1280 points at 500 Hz"));
  CHECK_THAT(sim.out, Contains("robot RSI on 127.0.0.1:49152 every 4 ms"));
  CHECK_THAT(sim.out, Contains("camera off; 6 tubes"));
  const Run real = check_config(kRealCell);
  CHECK(real.exit_code == 0);
  REQUIRE(lines(real.out).size() == 1);
  CHECK_THAT(real.out, Contains("scanner llt at 192.168.10.20 (partial_xz)"));
  CHECK_THAT(real.out, Contains("gripper Modbus 192.168.2.30:502 unit 1; camera aravis at 192.168.11.20"));
}

TEST_CASE("check-config: every error of a file, each with file, line and key", "[cli][check]") {
  const std::string base = sim_cell_text();
  std::string text = replaced(base, "diameter: 12.0", "diameter: twelve");
  text = replaced(text, "pool_buffers: 32", "pool_buffers: 1");
  text = replaced(text, "cycle_ms: 4 ", "cycle_ms: {a: 1} ");
  text = replaced(text, "    stop: Stop\n", "");
  const std::string file = write_file("bad.yaml", text);
  const Run run = check_config(file);
  CHECK(run.exit_code == 3);
  const std::vector<std::string> out = lines(run.out);
  REQUIRE(out.size() == 4);
  CHECK(out[0] == at_line(file, line_of(base, "diameter: 12.0")) + "pellet.diameter: expected a number, got 'twelve'");
  CHECK(out[1] == at_line(file, line_of(base, "pool_buffers: 32")) + "scanner.llt.pool_buffers: 1 is out of range [2, 4096]");
  CHECK(out[2] == at_line(file, line_of(base, "cycle_ms: 4 ")) + "robot.cycle_ms: expected an integer, got a map");
  CHECK(out[3] == at_line(file, line_of(base, "telegram:")) + "robot.telegram: missing key 'stop'");
  CHECK(run.err == file + ": 4 errors\n");
}

TEST_CASE("check-config: malformed, empty, missing and wrong files are errors, not crashes", "[cli][check]") {
  const std::string unclosed = write_file("unclosed.yaml", "pellet: {diameter: 12\nbin: [\n");
  const Run syntax = check_config(unclosed);
  CHECK(syntax.exit_code == 3);
  CHECK(lines(syntax.out).size() == 1);
  CHECK_THAT(syntax.out, StartsWith(unclosed + ":") && Contains("YAML syntax error"));
  const Run empty = check_config(write_file("empty.yaml", ""));
  CHECK(empty.exit_code == 3);
  CHECK_THAT(empty.out, Contains("the file is empty"));
  const Run binary = check_config(write_file("binary.yaml", std::string("\x00\xff\x01pellet:\x7f", 11)));
  CHECK(binary.exit_code == 3);
  CHECK(lines(binary.out).size() >= 1);
  const Run missing = check_config("/nonexistent/cell.yaml");
  CHECK(missing.exit_code == 3);
  CHECK(missing.out == "/nonexistent/cell.yaml: cannot read cell config: no such file\n");
  const Run directory = check_config(work_dir().string());
  CHECK(directory.exit_code == 3);
  CHECK_THAT(directory.out, Contains("not a regular file"));
}

TEST_CASE("check-config: the llt driver's own refusals, for driver llt only", "[cli][check]") {
  const std::string real = slurp(kRealCell);
  // 3 points: the loader takes them, the partial x/z transfer cannot (its stamp needs 4 points).
  const std::string few_points = replaced(real, "points_per_profile: 1280", "points_per_profile: 3");
  const Run run = check_config(write_file("few.yaml", few_points));
  CHECK(run.exit_code == 3);
  REQUIRE(lines(run.out).size() == 1);
  CHECK_THAT(run.out, Contains("few.yaml: scanner llt: bad transfer format"));
  // An exposure longer than one profile period (500 Hz: 2000 us).
  const Run slow = check_config(write_file("slow.yaml", replaced(real, "exposure_us: 500 ", "exposure_us: 3000 ")));
  CHECK(slow.exit_code == 3);
  CHECK_THAT(slow.out, Contains("does not fit in one profile period"));
  // The sim driver does not use them.
  const Run sim = check_config(write_file("few-sim.yaml", replaced(few_points, "driver: llt ", "driver: sim ")));
  CHECK(sim.exit_code == 0);
}

TEST_CASE("check-config: a wrong command line is a usage error", "[cli][check]") {
  CHECK(check_config("").exit_code == 2);
  CHECK(check_config(sim_cell_path() + " " + sim_cell_path()).exit_code == 2);
  CHECK(check_config("--json " + sim_cell_path()).exit_code == 2);
}
