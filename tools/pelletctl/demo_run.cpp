#include "tools/pelletctl/demo_run.h"

#include <signal.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/common/error.h"
#include "core/config/config_loader.h"
#include "daemon/artifacts/report.h"
#include "daemon/operator/operator_client.h"
#include "sim_hal/cell_server/fault_script.h"
#include "tools/pelletctl/args.h"
#include "tools/pelletctl/demo_config.h"
#include "tools/pelletctl/demo_process.h"

namespace pelletcell::cli {
namespace fs = std::filesystem;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

DemoLayout::DemoLayout(const std::string& out_dir)
    : dir(fs::absolute(out_dir).lexically_normal().string()),
      config(dir + "/cell.yaml"),
      truth(dir + "/truth.json"),
      state_dir(dir + "/state"),
      socket(dir + "/pelletcelld.sock"),
      sim_log(dir + "/sim.log"),
      daemon_log(dir + "/daemon.log"),
      report(dir + "/report.json") {}

namespace {

constexpr int kStartAttempts = 3;        // fresh ports each time: another process may take ours
constexpr double kSimReadyTimeoutS = 120;  // the pile settles in Bullet before READY
constexpr double kDaemonReadyTimeoutS = 30;
constexpr int kPollMs = 250;

std::atomic<bool> g_interrupted{false};
extern "C" void on_interrupt(int) { g_interrupted = true; }

double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FileFormatError(path + ": cannot be read");
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// An earlier run's files would be taken for this run's: the journal would refill the tubes, old
// scan pictures would mix with new ones. Only the names this command writes are removed.
void clear_previous_run(const DemoLayout& run) {
  fs::create_directories(run.dir);
  for (const auto& path : {run.config, run.truth, run.socket, run.sim_log, run.daemon_log, run.report,
                           run.dir + "/events.jsonl"}) {
    fs::remove(path);
  }
  fs::remove_all(run.state_dir);
  for (const auto& entry : fs::directory_iterator(run.dir)) {
    const std::string name = entry.path().filename().string();
    const std::string ext = entry.path().extension().string();
    if (name.rfind("scan_", 0) == 0 && (ext == ".ply" || ext == ".png")) fs::remove(entry.path());
    if (name.rfind("camera_", 0) == 0 && ext == ".png") fs::remove(entry.path());
  }
}

int count_in(const json& status, const char* key) {
  for (const json* scope : {&status, status.contains("counters") ? &status["counters"] : nullptr}) {
    if (scope && scope->contains(key) && (*scope)[key].is_number_integer()) return (*scope)[key].get<int>();
  }
  return 0;
}

std::string text_in(const json& status, const char* key) {
  return status.contains(key) && status[key].is_string() ? status[key].get<std::string>() : std::string();
}

json result_of(const daemon::Reply& reply, const std::string& cmd) {
  if (!reply.ok) throw DeviceError("daemon refused '" + cmd + "': " + reply.error);
  return json::parse(reply.result_json);
}

class DemoRun {
 public:
  DemoRun(const DemoOptions& options, const DemoLayout& layout) : options_(options), run_(layout) {}

  DemoOutcome execute() {
    const std::string sim_program = find_program("pelletcell-sim", "sim_hal/cell_server/pelletcell-sim");
    const std::string daemon_program = find_program("pelletcelld", "daemon/pelletcelld");
    start_children(sim_program, daemon_program);
    DemoOutcome outcome;
    const auto started = Clock::now();
    try {
      follow_cell(outcome);
    } catch (const std::exception& e) {
      outcome.cause = std::string("lost the daemon: ") + e.what();
    }
    const double run_seconds = since(started);
    std::optional<json> stats = collect_stats(outcome);
    stop_children(outcome);
    build_report_file(outcome, stats, run_seconds);
    return outcome;
  }

 private:
  void log(const std::string& line) const {
    if (!options_.quiet) spdlog::info("{}", line);
  }

  void write_config(const DemoPorts& ports) {
    const std::string text = demo_config_text(read_file(options_.config_path), ports, {run_.state_dir, run_.socket, own_group_name()},
                                              options_.config_path);
    std::ofstream(run_.config, std::ios::trunc) << text;
    load_cell_config(run_.config);  // the copy must be as valid as the original
  }

  void start_children(const std::string& sim_program, const std::string& daemon_program) {
    std::string last_failure;
    for (int attempt = 1; attempt <= kStartAttempts; ++attempt) {
      const DemoPorts ports = pick_free_ports();
      write_config(ports);
      log("ports: RSI " + std::to_string(ports.rsi) + "/udp, Modbus " + std::to_string(ports.modbus) +
          "/tcp, scanner " + std::to_string(ports.scanner) + "/tcp, camera " + std::to_string(ports.camera) +
          "/tcp (attempt " + std::to_string(attempt) + ")");
      // The daemon first: its RSI socket must listen before the robot switches RSI on (the
      // controller's Timeout runs out in 400 ms; a daemon that starts later on a loaded machine
      // would meet a session that already ended in RSITimeout). The devices reconnect to the
      // gripper and scanner servers by themselves once the simulator is up.
      daemon_ = std::make_unique<ChildProcess>(
          "pelletcelld",
          std::vector<std::string>{daemon_program, "--config", run_.config, "--state-dir", run_.state_dir, "--socket",
                                   run_.socket, "--run-dir", run_.dir},
          run_.daemon_log, false);
      if (!connect_daemon()) {
        last_failure = "pelletcelld did not answer on " + run_.socket + " (" + daemon_->stop(5) + "); see " +
                       run_.daemon_log;
        log(last_failure);
        continue;
      }
      std::vector<std::string> sim_argv{sim_program, "--config", run_.config, "--pellets", std::to_string(options_.pellets),
                                        "--seed", std::to_string(options_.seed), "--truth", run_.truth,
                                        "--camera-listen", "127.0.0.1:" + std::to_string(ports.camera)};
      if (!options_.faults_path.empty()) {
        sim_argv.push_back("--faults");
        sim_argv.push_back(fs::absolute(options_.faults_path).string());
      }
      sim_ = std::make_unique<ChildProcess>("pelletcell-sim", sim_argv, run_.sim_log, true);
      const auto ready = sim_->wait_for_line("READY", kSimReadyTimeoutS);
      if (ready) {
        log("pelletcell-sim: " + *ready);
        return;
      }
      last_failure = "pelletcell-sim did not say READY (" + sim_->stop(5) + "); see " + run_.sim_log;
      log(last_failure);
      daemon_->stop(10);
    }
    throw DeviceError("could not start the cell after " + std::to_string(kStartAttempts) + " attempts: " + last_failure);
  }

  bool connect_daemon() {
    const auto started = Clock::now();
    while (since(started) < kDaemonReadyTimeoutS && daemon_->running() && !g_interrupted) {
      try {
        auto client = std::make_unique<daemon::OperatorClient>(run_.socket);
        if (client->call("status", {}, 2000).ok) {
          client_ = std::move(client);
          log("pelletcelld: answering on " + run_.socket);
          return true;
        }
      } catch (const Error&) {
        // not listening yet
      }
      usleep(100000);
    }
    return false;
  }

  // The daemon started before the simulator: wait until its devices have found the robot, the
  // gripper I/O and the scanner (they reconnect with backoff), so `start` does not meet a
  // device that is still connecting.
  bool wait_for_devices(std::string& missing) {
    constexpr double kDevicesTimeoutS = 30;
    const auto started = Clock::now();
    while (since(started) < kDevicesTimeoutS && !g_interrupted) {
      const json status = result_of(client_->call("status"), "status");
      const json devices = status.value("devices", json::object());
      const bool rsi = devices.value("rsi", json::object()).value("state", "") == "active";
      const bool gripper = devices.value("gripper", json::object()).value("connected", false);
      const std::string scanner_state = devices.value("scanner", json::object()).value("state", "");
      const bool scanner = scanner_state == "connected" || scanner_state == "acquiring";
      // The camera is optional: waited for only while it is on its way (so the first scan gets
      // its picture); disabled or faulted it is not waited for.
      const std::string camera_state = devices.value("camera", json::object()).value("state", "");
      const bool camera = camera_state != "connecting" && camera_state != "reconnecting";
      if (rsi && gripper && scanner && camera) return true;
      missing = std::string(rsi ? "" : " robot (RSI)") + (gripper ? "" : " gripper I/O") + (scanner ? "" : " scanner") +
                (camera ? "" : " camera");
      usleep(100000);
    }
    return false;
  }

  std::string camera_state_now() {
    const json status = result_of(client_->call("status"), "status");
    return status.value("devices", json::object()).value("camera", json::object()).value("state", "absent");
  }

  void follow_cell(DemoOutcome& outcome) {
    const double timeout = options_.timeout_s > 0 ? options_.timeout_s : 120.0 + 20.0 * options_.pellets;
    std::string missing;
    if (!wait_for_devices(missing)) {
      outcome.cause = "the daemon's devices did not come up:" + missing;
      return;
    }
    log("pelletcelld: robot, gripper I/O and scanner connected (camera: " + camera_state_now() + ")");
    const auto reply = client_->call("start");
    if (!reply.ok) {
      outcome.cause = "the daemon refused start: " + reply.error;
      return;
    }
    const auto started = Clock::now();
    auto last_change = started;
    std::string last_view;
    for (;;) {
      if (g_interrupted) return void(outcome.cause = "interrupted");
      if (!daemon_->running()) return void(outcome.cause = "pelletcelld ended (" + daemon_->describe_exit() + ")");
      if (!sim_->running()) return void(outcome.cause = "pelletcell-sim ended (" + sim_->describe_exit() + ")");
      const json status = result_of(client_->call("status"), "status");
      const std::string state = text_in(status, "state");
      const int inserted = count_in(status, "inserted");
      const std::string view = state + " " + std::to_string(inserted) + " " + std::to_string(count_in(status, "scans")) +
                               " " + std::to_string(count_in(status, "picks_attempted"));
      if (view != last_view) {
        last_view = view;
        last_change = Clock::now();
        std::ostringstream line;
        line.precision(1);
        line << std::fixed << "[" << since(started) << " s] " << state;
        if (const auto cause = text_in(status, "cause"); !cause.empty()) line << " (" << cause << ")";
        line << "  inserted " << inserted << "/" << options_.pellets << ", scans " << count_in(status, "scans")
             << ", picks " << count_in(status, "picks_attempted") << " (" << count_in(status, "failed_picks")
             << " failed)";
        log(line.str());
      }
      if (state == "bin_empty") return void(outcome.bin_emptied = true);
      if (state == "faulted") {
        const std::string fault = text_in(status, "fault"), cause = text_in(status, "cause");
        outcome.cause = "the cell faulted: " + fault + (cause.empty() || cause == fault ? "" : " (" + cause + ")");
        return;
      }
      if (state == "tubes_full") return void(outcome.cause = "every tube is full or marked");
      const bool waiting = state == "nothing_pickable" || state == "idle" || state == "paused";
      if (waiting && since(last_change) > options_.stall_s) {
        outcome.cause = "the cell stopped in " + state + " (" + text_in(status, "cause") + ") for " +
                        std::to_string(static_cast<int>(options_.stall_s)) + " s";
        return;
      }
      if (since(started) > timeout) {
        outcome.cause = "timeout: the bin was not empty after " + std::to_string(static_cast<int>(timeout)) +
                        " s (state " + state + ")";
        return;
      }
      usleep(kPollMs * 1000);
    }
  }

  std::optional<json> collect_stats(DemoOutcome& outcome) {
    if (!client_ || !daemon_->running()) return std::nullopt;
    try {
      return result_of(client_->call("stats"), "stats");
    } catch (const std::exception& e) {
      if (outcome.cause.empty() && !outcome.bin_emptied) outcome.cause = e.what();
      log(std::string("stats: ") + e.what());
      return std::nullopt;
    }
  }

  void stop_children(DemoOutcome& outcome) {
    if (client_ && daemon_->running()) {
      try {
        const auto reply = client_->call("shutdown", {}, 5000);
        if (!reply.ok) log("the daemon refused shutdown: " + reply.error);
      } catch (const std::exception& e) {
        log(std::string("shutdown: ") + e.what());
      }
    }
    client_.reset();
    if (!daemon_->wait_exit(20)) log("pelletcelld did not exit after shutdown; SIGTERM");
    const std::string daemon_end = daemon_->stop(10);
    const std::string sim_end = sim_->stop(15);
    log("pelletcelld " + daemon_end + ", pelletcell-sim " + sim_end);
    if (outcome.bin_emptied && daemon_->exit_code() != 0) {
      outcome.cause = "pelletcelld ended with " + daemon_end + " after the bin was emptied";
    }
  }

  void build_report_file(DemoOutcome& outcome, const std::optional<json>& stats, double run_seconds) {
    if (!stats) {
      if (outcome.cause.empty()) outcome.cause = "no stats from the daemon";
      return;
    }
    try {
      const json truth = json::parse(read_file(run_.truth));
      const json report = artifacts::build_report(*stats, truth, run_seconds);
      outcome.report_json = report.dump(2);
      std::ofstream(run_.report, std::ios::trunc) << outcome.report_json << "\n";
      outcome.report_path = run_.report;
      outcome.report_text = artifacts::format_report(report) + camera_pictures_line(report.at("scans").get<int>());
      outcome.complete = artifacts::report_complete(report);
    } catch (const std::exception& e) {
      outcome.cause += std::string(outcome.cause.empty() ? "" : "; ") + "no report: " + e.what();
    }
  }

  // The daemon writes camera_NNN.png beside scan_NNN.png when its camera gave a frame; not a
  // key of report.json (issue 6 fixes those), a line of the printed report.
  std::string camera_pictures_line(int scans) const {
    int pictures = 0;
    for (const auto& entry : fs::directory_iterator(run_.dir)) {
      const std::string name = entry.path().filename().string();
      pictures += name.rfind("camera_", 0) == 0 && entry.path().extension() == ".png";
    }
    const std::string line = "camera pictures     " + std::to_string(pictures) + " of " + std::to_string(scans) +
                             " scans\n";
    log(line.substr(0, line.size() - 1));
    return line;
  }

  const DemoOptions& options_;
  const DemoLayout& run_;
  std::unique_ptr<ChildProcess> sim_, daemon_;
  std::unique_ptr<daemon::OperatorClient> client_;
};

// SIGINT / SIGTERM end the run the orderly way (children stopped, logs kept) instead of killing
// pelletctl in the middle; the previous handlers come back afterwards.
class InterruptGuard {
 public:
  InterruptGuard() {
    g_interrupted = false;
    struct sigaction action {};
    action.sa_handler = on_interrupt;
    sigemptyset(&action.sa_mask);
    sigaction(SIGINT, &action, &old_int_);
    sigaction(SIGTERM, &action, &old_term_);
  }
  ~InterruptGuard() {
    sigaction(SIGINT, &old_int_, nullptr);
    sigaction(SIGTERM, &old_term_, nullptr);
  }
  InterruptGuard(const InterruptGuard&) = delete;
  InterruptGuard& operator=(const InterruptGuard&) = delete;

 private:
  struct sigaction old_int_ {}, old_term_ {};
};

}  // namespace

DemoOutcome run_demo(const DemoOptions& options) {
  const DemoLayout layout(options.out_dir);
  if (layout.socket.size() >= 108) {
    throw UsageError("--out: " + layout.socket + " is too long for a Unix socket path (" +
                     std::to_string(layout.socket.size()) + " of at most 107 characters)");
  }
  load_cell_config(options.config_path);  // a bad config (exit 3) leaves an earlier run's files alone
  if (!options.faults_path.empty()) {
    // A bad script is the user's input (exit 3 naming file and line), not a simulator that did not start.
    sim::parse_fault_script(read_file(options.faults_path), options.faults_path);
  }
  clear_previous_run(layout);
  const InterruptGuard guard;
  return DemoRun(options, layout).execute();
}

}  // namespace pelletcell::cli
