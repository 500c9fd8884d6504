#pragma once
// A child process of pelletctl demo: started with fork/exec, its stderr (and stdout) appended to
// a log file, optionally its stdout read line by line first (to wait for "READY"). The child gets
// SIGTERM if pelletctl dies, so a crashed demo leaves no simulator or daemon behind.
#include <sys/types.h>

#include <optional>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

namespace pelletcell::cli {

class ChildProcess {
 public:
  // argv[0] is the program's path. Throws DeviceError when it cannot be started (the exec error
  // is reported, not left to the log).
  ChildProcess(std::string name, const std::vector<std::string>& argv, const std::string& log_path,
               bool read_stdout);
  ~ChildProcess();  // SIGKILL and reap if still running
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  const std::string& name() const { return name_; }
  pid_t pid() const { return pid_; }
  // Reads stdout (read_stdout only) until a line starts with prefix and returns that line; every
  // line is copied into the log. nullopt when the child closed stdout or exited, or on timeout.
  // After a match the rest of stdout goes on being copied into the log.
  std::optional<std::string> wait_for_line(std::string_view prefix, double timeout_s);
  bool running();
  bool wait_exit(double timeout_s);
  void send(int signal);
  // SIGTERM, up to grace_s for the exit, then SIGKILL. Returns describe_exit().
  std::string stop(double grace_s);
  // "exit 0", "exit 3", "killed by signal 9", "running".
  std::string describe_exit() const;
  std::optional<int> exit_code() const;  // when it exited normally

 private:
  void reap(int status);
  void drain_stdout();

  std::string name_;
  pid_t pid_ = -1;
  int stdout_fd_ = -1, log_fd_ = -1;
  bool exited_ = false;
  int status_ = 0;
  std::string pending_;
  std::thread drainer_;
};

// The program next to this pelletctl's build tree (BUILD/<relative_in_build>), else `name` in PATH.
// Throws DeviceError naming both places when neither has it.
std::string find_program(const std::string& name, const std::string& relative_in_build);

}  // namespace pelletcell::cli
