#include "tests/cell_faults/cell_run.h"

#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdlib>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "core/common/error.h"
#include "daemon/operator/operator_client.h"
#include "tools/pelletctl/demo_config.h"
#include "tools/pelletctl/demo_process.h"

namespace pelletcell::faults_test {
namespace fs = std::filesystem;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

namespace {

constexpr double kSimReadyTimeoutS = 120;  // the pile settles in Bullet before READY
constexpr double kDaemonReadyTimeoutS = 30;
constexpr double kDevicesTimeoutS = 30;
constexpr const char* kSessionEnded = "rsi: session ended";  // pelletcell-sim's log line

double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

std::string tail(const std::string& text, std::size_t n) { return text.size() > n ? text.substr(text.size() - n) : text; }

}  // namespace

CellRun::CellRun(CellRunOptions options) : options_(std::move(options)) {
  dir_ = (fs::temp_directory_path() / ("pelletcell_faults_" + options_.name + "_" + std::to_string(::getpid()))).string();
  config_ = dir_ + "/cell.yaml";
  state_dir_ = dir_ + "/state";
  socket_ = dir_ + "/pelletcelld.sock";
  truth_ = dir_ + "/truth.json";
  sim_log_ = dir_ + "/sim.log";
  daemon_log_ = dir_ + "/daemon.log";
  fs::remove_all(dir_);
  fs::create_directories(dir_);
  const std::string build = PELLETCELL_BINARY_DIR;
  // PELLETCELL_FAULTS_DAEMON: another pelletcelld (e.g. one built before a fix) against this harness.
  const char* daemon_override = std::getenv("PELLETCELL_FAULTS_DAEMON");
  daemon_program_ = daemon_override && *daemon_override ? daemon_override : build + "/daemon/pelletcelld";
  sim_program_ = build + "/sim_hal/cell_server/pelletcell-sim";
  pelletctl_program_ = build + "/tools/pelletctl/pelletctl";

  const std::string source = std::string(PELLETCELL_SOURCE_DIR) + "/config/sim-cell.yaml";
  const cli::DemoPorts ports = cli::pick_free_ports();
  std::ofstream(config_, std::ios::trunc)
      << cli::demo_config_text(read_text(source), ports, {state_dir_, socket_, cli::own_group_name()}, source);

  start_daemon();
  std::vector<std::string> sim_argv{sim_program_, "--config", config_, "--pellets", std::to_string(options_.pellets),
                                    "--seed", std::to_string(options_.seed), "--truth", truth_};
  for (const std::string& fault : options_.faults) {
    sim_argv.push_back("--fault");
    sim_argv.push_back(fault);
  }
  sim_ = std::make_unique<cli::ChildProcess>("pelletcell-sim", sim_argv, sim_log_, true);
  if (!sim_->wait_for_line("READY", kSimReadyTimeoutS)) {
    throw std::runtime_error("pelletcell-sim did not say READY (" + sim_->stop(5) + ")\n" + logs());
  }
  wait_for_devices();
}

CellRun::~CellRun() {
  events_.reset();
  client_.reset();
  if (daemon_) daemon_->stop(10);
  if (sim_) sim_->stop(10);
}

void CellRun::start_daemon() { launch_daemon(); }

void CellRun::launch_daemon() {
  events_.reset();
  client_.reset();
  daemon_ = std::make_unique<cli::ChildProcess>(
      "pelletcelld",
      std::vector<std::string>{daemon_program_, "--config", config_, "--state-dir", state_dir_, "--socket", socket_,
                               "--run-dir", dir_},
      daemon_log_, false);
  connect_daemon();
  if (sim_) wait_for_devices();
}

std::size_t CellRun::sim_log_count(const char* line) const {
  const std::string log = sim_log();
  std::size_t n = 0;
  for (auto at = log.find(line); at != std::string::npos; at = log.find(line, at + 1)) ++n;
  return n;
}

void CellRun::connect_daemon() {
  const auto started = Clock::now();
  while (since(started) < kDaemonReadyTimeoutS && daemon_->running()) {
    try {
      auto client = std::make_unique<daemon::OperatorClient>(socket_);
      if (client->call("status", {}, 2000).ok) {
        client_ = std::move(client);
        return;
      }
    } catch (const Error&) {
      // not listening yet
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  throw std::runtime_error("pelletcelld did not answer on " + socket_ + " (" + daemon_->describe_exit() + ")\n" + logs());
}

// The devices reconnect with backoff: `start` before they are up would fault on a missing device.
void CellRun::wait_for_devices() {
  wait_for(
      [](const Status& s) {
        const json devices = s.value("devices", json::object());
        const std::string scanner = devices.value("scanner", json::object()).value("state", "");
        return devices.value("rsi", json::object()).value("state", "") == "active" &&
               devices.value("gripper", json::object()).value("connected", false) &&
               (scanner == "connected" || scanner == "acquiring");
      },
      kDevicesTimeoutS, "robot, gripper I/O and scanner connected");
}

std::string CellRun::try_call(const std::string& cmd) {
  const daemon::Reply reply = client_->call(cmd, {}, 10000);
  return reply.ok ? std::string() : reply.error;
}

json CellRun::call(const std::string& cmd) {
  const daemon::Reply reply = client_->call(cmd, {}, 10000);
  if (!reply.ok) throw std::runtime_error("daemon refused '" + cmd + "': " + reply.error);
  return json::parse(reply.result_json);
}

Status CellRun::status() { return call("status"); }

Status CellRun::wait_for(const std::function<bool(const Status&)>& done, double timeout_s, const std::string& what) {
  const auto started = Clock::now();
  Status last;
  for (;;) {
    if (!daemon_->running()) {
      throw std::runtime_error("pelletcelld ended (" + daemon_->describe_exit() + ") while waiting for " + what);
    }
    if (sim_ && !sim_->running()) {
      throw std::runtime_error("pelletcell-sim ended (" + sim_->describe_exit() + ") while waiting for " + what);
    }
    last = status();
    if (done(last)) return last;
    if (since(started) > timeout_s) {
      throw std::runtime_error("timeout after " + std::to_string(static_cast<int>(timeout_s)) + " s waiting for " +
                               what + "; last status: " + last.dump());
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
}

Status CellRun::wait_for_state(const std::string& state, double timeout_s) {
  return wait_for([&](const Status& s) { return s.value("state", "") == state; }, timeout_s, "state " + state);
}

json CellRun::wait_for_event(const std::function<bool(const json&)>& match, double timeout_s, const std::string& what) {
  if (!events_) {
    events_ = std::make_unique<daemon::OperatorClient>(socket_);
    const daemon::Reply reply = events_->call("events", {}, 5000);
    if (!reply.ok) throw std::runtime_error("events refused: " + reply.error);
  }
  const auto started = Clock::now();
  while (since(started) < timeout_s) {
    const int left_ms = static_cast<int>((timeout_s - since(started)) * 1000) + 1;
    const std::optional<daemon::Reply> line = events_->next(std::min(left_ms, 500));
    if (!line || !line->is_event) continue;
    const json event = json::parse(line->result_json);
    if (match(event)) return event;
  }
  throw std::runtime_error("timeout after " + std::to_string(static_cast<int>(timeout_s)) + " s waiting for event " +
                           what);
}

void CellRun::kill_daemon(bool wait_for_session_end) {
  const auto sessions_ended = [this] { return sim_log_count(kSessionEnded); };
  const std::size_t ended_before = sessions_ended();
  events_.reset();
  client_.reset();
  daemon_->send(SIGKILL);
  daemon_->wait_exit(10);
  if (!wait_for_session_end) return;
  const auto killed = Clock::now();
  while (sessions_ended() == ended_before) {
    if (since(killed) > 10) throw std::runtime_error("the robot's RSI session did not end after the kill\n" + logs());
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

std::string CellRun::finish() {
  std::string daemon_end = "not running";
  if (daemon_ && daemon_->running()) {
    try {
      final_stats_ = call("stats");
      client_->call("shutdown", {}, 5000);
    } catch (const std::exception&) {
      // the exit code below says how it ended
    }
    events_.reset();
    client_.reset();
    daemon_->wait_exit(20);
    daemon_end = daemon_->stop(10);
  }
  if (sim_) sim_->stop(15);
  return daemon_end;
}

json CellRun::truth() const { return json::parse(read_text(truth_)); }

std::vector<json> CellRun::logged_events(const std::string& kind) const {
  std::vector<json> out;
  std::istringstream lines(read_text(dir_ + "/events.jsonl"));
  for (std::string line; std::getline(lines, line);) {
    if (line.empty()) continue;
    json event = json::parse(line, nullptr, false);
    if (event.is_discarded()) continue;  // a line torn by the SIGKILL
    if (kind.empty() || event.value("kind", "") == kind) out.push_back(std::move(event));
  }
  return out;
}

int CellRun::pelletctl(const std::vector<std::string>& args, std::string* out) const {
  std::string command = pelletctl_program_;
  for (const std::string& a : args) command += " '" + a + "'";
  command += " --socket '" + socket_ + "' 2>>'" + dir_ + "/pelletctl.err'";
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return -1;
  std::string text;
  char chunk[4096];
  for (std::size_t n; (n = fread(chunk, 1, sizeof chunk, pipe)) > 0;) text.append(chunk, n);
  const int status = pclose(pipe);
  if (out) *out = text;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string CellRun::daemon_log() const { return read_text(daemon_log_); }
std::string CellRun::sim_log() const { return read_text(sim_log_); }

std::string CellRun::logs() const {
  return "run directory: " + dir_ + "\n--- sim.log (tail) ---\n" + tail(sim_log(), 4000) +
         "\n--- daemon.log (tail) ---\n" + tail(daemon_log(), 6000);
}

std::string disagreements(const json& stats, const json& truth, int pellets) {
  std::ostringstream out;
  const int inserted = stats.value("inserted", -1);
  std::vector<int> daemon_tubes = stats.value("tubes", std::vector<int>{});
  std::vector<int> truth_tubes;
  for (const auto& tube : truth.at("tubes")) truth_tubes.push_back(static_cast<int>(tube.size()));
  if (truth.at("pellets_initial") != pellets) out << "truth pellets_initial " << truth.at("pellets_initial") << "\n";
  if (inserted != pellets) out << "daemon inserted " << inserted << " of " << pellets << "\n";
  if (truth.at("events").at("inserted") != inserted) {
    out << "truth inserted " << truth.at("events").at("inserted") << " != daemon " << inserted << "\n";
  }
  if (truth.at("in_bin") != 0) out << "truth: " << truth.at("in_bin") << " still in the bin\n";
  if (!truth.at("held").is_null()) out << "truth: pellet " << truth.at("held") << " still on the cup\n";
  if (!truth.at("lost").empty()) out << "truth: lost " << truth.at("lost").dump() << "\n";
  if (!truth.at("jammed").empty()) out << "truth: jammed tubes " << truth.at("jammed").dump() << "\n";
  if (daemon_tubes != truth_tubes) out << "tubes: daemon " << json(daemon_tubes) << " truth " << json(truth_tubes) << "\n";
  if (std::accumulate(daemon_tubes.begin(), daemon_tubes.end(), 0) != inserted) out << "daemon tubes do not sum to inserted\n";
  return out.str();
}

}  // namespace pelletcell::faults_test
