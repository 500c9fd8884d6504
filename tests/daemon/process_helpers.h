#pragma once
// Runs the built pelletcelld as a child process for the process tests: environment of our
// choosing, stderr to a log file, exit status collected.
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace pelletcell::daemon::test {

inline std::string daemon_binary() { return std::string(PELLETCELL_BINARY_DIR) + "/daemon/pelletcelld"; }
inline std::string pelletctl_binary() { return std::string(PELLETCELL_BINARY_DIR) + "/tools/pelletctl/pelletctl"; }
inline std::string sim_config() { return std::string(PELLETCELL_SOURCE_DIR) + "/config/sim-cell.yaml"; }

class Child {
 public:
  // env: extra NAME=VALUE entries on top of ours (NOTIFY_SOCKET and WATCHDOG_* removed first).
  Child(const std::vector<std::string>& argv, const std::vector<std::string>& env, const std::string& log_path) {
    pid_ = fork();
    if (pid_ == 0) {
      const int log = open(log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      dup2(log, 2);
      dup2(log, 1);
      unsetenv("NOTIFY_SOCKET");
      unsetenv("WATCHDOG_USEC");
      unsetenv("WATCHDOG_PID");
      unsetenv("JOURNAL_STREAM");
      for (const auto& e : env) putenv(const_cast<char*>(e.c_str()));
      std::vector<char*> args;
      for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
      args.push_back(nullptr);
      execv(args[0], args.data());
      _exit(127);
    }
  }
  ~Child() {
    if (pid_ > 0 && !status_) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
  }
  pid_t pid() const { return pid_; }
  void signal(int sig) const { kill(pid_, sig); }
  // The exit code, or nullopt if still running after timeout_ms (-signal when killed).
  std::optional<int> wait(int timeout_ms) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
    while (!status_) {
      int status = 0;
      const pid_t r = waitpid(pid_, &status, WNOHANG);
      if (r == pid_) {
        status_ = WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
        break;
      }
      if (std::chrono::steady_clock::now() > deadline) return std::nullopt;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return status_;
  }

 private:
  pid_t pid_ = -1;
  std::optional<int> status_;
};

// Runs a command to completion; its stdout and exit code.
struct RunResult {
  int code = -1;
  std::string out;
};
inline RunResult run_command(const std::string& command) {
  RunResult result;
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (pipe == nullptr) return result;
  char buffer[4096];
  std::size_t n = 0;
  while ((n = fread(buffer, 1, sizeof buffer, pipe)) > 0) result.out.append(buffer, n);
  const int status = pclose(pipe);
  result.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

inline std::string read_file(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace pelletcell::daemon::test
