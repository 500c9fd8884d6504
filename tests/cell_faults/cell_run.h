#pragma once
// One simulated cell run through the real processes, for the end-to-end fault tests: a fresh run
// directory, a copy of config/sim-cell.yaml with free loopback ports (pelletctl demo's
// demo_config), pelletcelld started first (its RSI socket must listen before the robot switches
// RSI on), then pelletcell-sim with a fault script (--fault SPEC...) and --truth. The test drives
// the daemon over its operator socket (status, start, reset, events) or through the built
// pelletctl, may SIGKILL and restart the daemon on the same state directory, and compares the
// daemon's counts with the simulator's truth.json at the end.
#include <cstdint>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace pelletcell::cli {
class ChildProcess;
}
namespace pelletcell::daemon {
class OperatorClient;
}

namespace pelletcell::faults_test {

struct CellRunOptions {
  std::string name;                 // run directory: TMP/pelletcell_faults_<name>_<pid>
  int pellets = 4;
  std::uint64_t seed = 3;
  std::vector<std::string> faults;  // pelletcell-sim --fault "SPEC" (sim_hal/cell_server/fault_script.h)
};

using Status = nlohmann::json;

class CellRun {
 public:
  // Starts both processes and waits until the daemon's robot, gripper I/O and scanner are
  // connected. Throws std::runtime_error (with the logs) when the cell does not come up.
  explicit CellRun(CellRunOptions options);
  ~CellRun();  // both children stopped (SIGTERM, then SIGKILL)
  CellRun(const CellRun&) = delete;
  CellRun& operator=(const CellRun&) = delete;

  const std::string& dir() const { return dir_; }
  const std::string& socket() const { return socket_; }

  // A command over the socket; the reply's result, or std::runtime_error with the daemon's error.
  nlohmann::json call(const std::string& cmd);
  // A command whose refusal is an answer, not a failure: "" accepted, else the error.
  std::string try_call(const std::string& cmd);
  Status status();

  // Polls status every 50 ms until `done(status)`; std::runtime_error naming `what` and the last
  // status on timeout or when the daemon or the simulator exits.
  Status wait_for(const std::function<bool(const Status&)>& done, double timeout_s, const std::string& what);
  Status wait_for_state(const std::string& state, double timeout_s);
  // The event stream (a second connection, subscribed on first use): the next event for which
  // `match` holds, or std::runtime_error on timeout.
  nlohmann::json wait_for_event(const std::function<bool(const nlohmann::json&)>& match, double timeout_s,
                                const std::string& what);

  // SIGKILL, reaped; the socket file stays behind like after a crash. With
  // wait_for_session_end, then waits until the simulated robot has ended the RSI session the
  // dead daemon left (RSITimeout, 100 cycles), as an operator would; without, the caller may
  // restart the daemon into that dying session at once, as a supervisor does (the daemon must
  // wait for the next session by itself: docs/daemon.md, "Where an RSI session starts").
  void kill_daemon(bool wait_for_session_end = true);
  // Same config and state directory; waits for the socket and the devices (RSI active), once:
  // a daemon that cannot cope with the session it meets is a failure, not retried.
  void start_daemon();
  // `shutdown` to the daemon (waits for its exit), then SIGTERM to the simulator, which writes its
  // final truth. Returns the daemon's exit ("exit 0", ...).
  std::string finish();
  nlohmann::json truth() const;  // truth.json as the simulator last wrote it
  // The daemon's events.jsonl (every process of this run appends to it) of one kind ("" = all).
  std::vector<nlohmann::json> logged_events(const std::string& kind = "") const;
  nlohmann::json final_stats() const { return final_stats_; }  // `stats` just before finish()

  // The built pelletctl with `--socket` of this run appended; exit code, stdout into *out.
  int pelletctl(const std::vector<std::string>& args, std::string* out = nullptr) const;

  // sim.log head and daemon.log tail, for failure messages.
  std::string logs() const;
  std::string daemon_log() const;
  std::string sim_log() const;

 private:
  void launch_daemon();
  void connect_daemon();
  void wait_for_devices();
  std::size_t sim_log_count(const char* line) const;

  CellRunOptions options_;
  std::string dir_, config_, state_dir_, socket_, truth_, sim_log_, daemon_log_;
  std::string daemon_program_, sim_program_, pelletctl_program_;
  std::unique_ptr<cli::ChildProcess> daemon_, sim_;
  std::unique_ptr<daemon::OperatorClient> client_, events_;
  nlohmann::json final_stats_;
};

// Every pellet of the bin in a tube per the simulator's truth and per the daemon, pellet for
// pellet tube by tube; "" when so, else what differs (one line per disagreement).
std::string disagreements(const nlohmann::json& stats, const nlohmann::json& truth, int pellets);

}  // namespace pelletcell::faults_test
