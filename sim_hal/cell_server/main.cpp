// pelletcell-sim: the simulated cell as a process (docs/sim-cell.md). Serves the robot (RSI/UDP),
// the gripper I/O (Modbus TCP) and the scanner profile stream over one CellWorld until SIGTERM or
// SIGINT, then writes the truth file and exits 0. Exit 2: bad arguments; 3: a bad config, scene
// or fault file; 1: a server could not start.
#include <pthread.h>
#include <signal.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>

#include "core/common/error.h"
#include "core/config/config_loader.h"
#include "sim_hal/cell_server/cell_server.h"
#include "sim_hal/cell_server/sim_args.h"
#include "sim_hal/world/pile.h"

namespace {

using namespace pelletcell;
using namespace pelletcell::sim;

std::string read_text(const std::string& path, const char* what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FileFormatError(std::string(what) + " " + path + ": cannot be read");
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

Scene load_pile(const SimArgs& args, const CellConfig& config, std::uint64_t seed) {
  if (!args.scene_path.empty()) {
    Scene scene = read_scene_file(args.scene_path);
    spdlog::info("pile: {} pellets from {}", scene.pellets.size(), args.scene_path);
    return scene;
  }
  PileOptions options;
  options.pellets = args.pellets.value_or(kDefaultPellets);
  options.seed = seed;
  const auto started = std::chrono::steady_clock::now();
  Scene scene = generate_pile(options, config.pellet, config.bin, config.classification);
  spdlog::info("pile: {} pellets, seed {}, generated in {:.0f} ms", scene.pellets.size(), seed,
               std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - started).count());
  return scene;
}

std::vector<FaultSpec> load_faults(const SimArgs& args) {
  std::vector<FaultSpec> faults;
  if (!args.faults_path.empty()) faults = parse_fault_script(read_text(args.faults_path, "fault script"), args.faults_path);
  for (const std::string& spec : args.inline_faults) faults.push_back(parse_fault_spec(spec, "--fault \"" + spec + "\""));
  for (const FaultSpec& f : faults) spdlog::info("fault scheduled: {}", describe(f));
  return faults;
}

int run(const SimArgs& args) {
  // Blocked before any thread exists, so every thread inherits it and only sigwait below sees the
  // signals; one that comes while the pile settles waits there and ends the run cleanly.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  const CellConfig config = load_cell_config(args.config_path);
  Scene pile;
  std::uint64_t seed = args.seed.value_or(1);
  if (!args.scene_path.empty()) {
    pile = load_pile(args, config, seed);
    if (!args.seed) seed = pile.seed;
  } else {
    pile = load_pile(args, config, seed);
  }
  SimCellSettings settings = settings_from(config, std::move(pile), seed);
  settings.faults = load_faults(args);
  if (args.modbus_listen) {
    settings.modbus_address = args.modbus_listen->address;
    settings.modbus_port = args.modbus_listen->port;
  }
  if (args.scanner_listen) {
    settings.scanner_address = args.scanner_listen->address;
    settings.scanner_port = args.scanner_listen->port;
  }
  if (args.camera_listen) {
    settings.camera_enabled = true;
    settings.camera_address = args.camera_listen->address;
    settings.camera_port = args.camera_listen->port;
  }
  settings.truth_path = args.truth_path;
  settings.rsi_restart_ms = args.rsi_restart_ms;
  // The robot's clock runs SCHED_FIFO where permitted, as a KR C4's does (and as the in-process
  // cells of the tests run it): as an ordinary thread beside a loaded machine's builds it sent
  // telegrams up to 100 ms late at load 6 (2.3 ms SCHED_FIFO) and, at load 20, once stayed
  // silent past the daemon's 200 ms link loss, a fault the real robot does not cause
  // (test_fault_rsi_silence; docs/testing.md).
  settings.realtime_robot = true;

  SimCellServer server(std::move(settings));
  try {
    server.start();
  } catch (const DeviceError& e) {
    spdlog::error("pelletcell-sim: {}", e.what());
    return 1;
  }
  std::printf("%s\n", server.ready_line().c_str());
  std::fflush(stdout);
  spdlog::info("{}", server.ready_line());

  int received = 0;
  sigwait(&signals, &received);
  spdlog::info("pelletcell-sim: {} received, stopping", received == SIGTERM ? "SIGTERM" : "SIGINT");
  server.stop();
  const SimCellStats s = server.stats();
  spdlog::info("pelletcell-sim: {} steps ({} overruns), {} profiles captured, {} missed, {} gapped ({:.0f} us CPU per "
               "profile), {} RSI sessions, {} faults applied",
               s.world_steps, s.step_overruns, s.profiles_captured, s.profiles_missed, s.profiles_gapped,
               s.capture_cpu_us_mean, s.rsi_sessions, s.faults_applied);
  spdlog::info("pelletcell-sim: robot thread {}", server.robot_counters().realtime_scheduling
                                                      ? "SCHED_FIFO"
                                                      : "not SCHED_FIFO (not permitted): its telegrams may come late");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  spdlog::set_default_logger(spdlog::stderr_color_mt("pelletcell-sim"));
  spdlog::set_pattern("%H:%M:%S.%e %^%l%$ %v");
  SimArgs args;
  try {
    args = parse_sim_args(std::vector<std::string>(argv + 1, argv + argc));
  } catch (const SimUsageError& e) {
    std::cerr << "pelletcell-sim: " << e.what() << "\n" << sim_usage();
    return 2;
  }
  if (args.help) {
    std::cout << sim_usage();
    return 0;
  }
  try {
    return run(args);
  } catch (const DeviceError& e) {
    std::cerr << "pelletcell-sim: " << e.what() << "\n";
    return 1;
  } catch (const Error& e) {  // ConfigError, FileFormatError, LimitError (too many pellets)
    std::cerr << "pelletcell-sim: " << e.what() << "\n";
    return 3;
  } catch (const std::exception& e) {
    std::cerr << "pelletcell-sim: " << e.what() << "\n";
    return 1;
  }
}
