#include "tools/pelletctl/demo_process.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>

#include "core/common/error.h"

namespace pelletcell::cli {
namespace {

using Clock = std::chrono::steady_clock;

void write_all(int fd, std::string_view text) {
  while (!text.empty()) {
    const ssize_t n = write(fd, text.data(), text.size());
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return;  // a full disk must not stop the demo; the log is best effort
    text.remove_prefix(static_cast<std::size_t>(n));
  }
}

double seconds_left(Clock::time_point deadline) {
  return std::chrono::duration<double>(deadline - Clock::now()).count();
}

// Between fork and exec only async-signal-safe calls: the argv is built before the fork.
[[noreturn]] void exec_child(const std::vector<char*>& argv, int log_fd, int stdout_fd, int error_fd, pid_t parent) {
  prctl(PR_SET_PDEATHSIG, SIGTERM);
  if (getppid() != parent) _exit(127);
  sigset_t none;
  sigemptyset(&none);
  sigprocmask(SIG_SETMASK, &none, nullptr);
  signal(SIGINT, SIG_DFL);
  signal(SIGTERM, SIG_DFL);
  signal(SIGPIPE, SIG_DFL);
  const int null_fd = open("/dev/null", O_RDONLY);
  if (null_fd >= 0) dup2(null_fd, 0);
  dup2(stdout_fd >= 0 ? stdout_fd : log_fd, 1);
  dup2(log_fd, 2);
  execv(argv[0], argv.data());
  const int error = errno;
  (void)!write(error_fd, &error, sizeof error);
  _exit(127);
}

}  // namespace

ChildProcess::ChildProcess(std::string name, const std::vector<std::string>& argv, const std::string& log_path,
                           bool read_stdout)
    : name_(std::move(name)) {
  if (argv.empty()) throw DeviceError(name_ + ": no program given");
  log_fd_ = open(log_path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (log_fd_ < 0) throw DeviceError(log_path + ": cannot open the log: " + std::strerror(errno));
  int out_pipe[2] = {-1, -1}, error_pipe[2] = {-1, -1};
  if ((read_stdout && pipe2(out_pipe, O_CLOEXEC) != 0) || pipe2(error_pipe, O_CLOEXEC) != 0) {
    close(log_fd_);
    throw DeviceError(name_ + ": pipe: " + std::strerror(errno));
  }
  std::vector<char*> c_argv;
  for (const auto& a : argv) c_argv.push_back(const_cast<char*>(a.c_str()));
  c_argv.push_back(nullptr);
  const pid_t parent = getpid();
  pid_ = fork();
  if (pid_ < 0) throw DeviceError(name_ + ": fork: " + std::strerror(errno));
  if (pid_ == 0) exec_child(c_argv, log_fd_, out_pipe[1], error_pipe[1], parent);
  if (read_stdout) {
    close(out_pipe[1]);
    stdout_fd_ = out_pipe[0];
  }
  close(error_pipe[1]);
  int exec_error = 0;
  ssize_t got;
  do {
    got = read(error_pipe[0], &exec_error, sizeof exec_error);
  } while (got < 0 && errno == EINTR);
  close(error_pipe[0]);
  if (got == static_cast<ssize_t>(sizeof exec_error)) {
    waitpid(pid_, &status_, 0);
    exited_ = true;
    if (stdout_fd_ >= 0) close(stdout_fd_);
    close(log_fd_);
    throw DeviceError(name_ + ": cannot run " + argv[0] + ": " + std::strerror(exec_error));
  }
}

ChildProcess::~ChildProcess() {
  if (!exited_) {
    kill(pid_, SIGKILL);
    int status = 0;
    if (waitpid(pid_, &status, 0) == pid_) reap(status);
  }
  if (drainer_.joinable()) drainer_.join();  // the pipe closes with the child
  if (stdout_fd_ >= 0) close(stdout_fd_);
  if (log_fd_ >= 0) close(log_fd_);
}

std::optional<std::string> ChildProcess::wait_for_line(std::string_view prefix, double timeout_s) {
  if (stdout_fd_ < 0 || drainer_.joinable()) return std::nullopt;
  const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(timeout_s));
  for (;;) {
    for (auto newline = pending_.find('\n'); newline != std::string::npos; newline = pending_.find('\n')) {
      std::string line = pending_.substr(0, newline);
      pending_.erase(0, newline + 1);
      write_all(log_fd_, line + "\n");
      if (line.compare(0, prefix.size(), prefix) == 0) {
        drainer_ = std::thread([this] { drain_stdout(); });
        return line;
      }
    }
    const double left = seconds_left(deadline);
    if (left <= 0) return std::nullopt;
    pollfd pfd{stdout_fd_, POLLIN, 0};
    const int rc = poll(&pfd, 1, static_cast<int>(std::min(left, 0.2) * 1000) + 1);
    if (rc < 0 && errno != EINTR) return std::nullopt;
    if (rc <= 0) {
      if (!running()) return std::nullopt;
      continue;
    }
    char chunk[4096];
    const ssize_t n = read(stdout_fd_, chunk, sizeof chunk);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return std::nullopt;  // stdout closed: the child is gone or will not say READY
    pending_.append(chunk, static_cast<std::size_t>(n));
  }
}

void ChildProcess::drain_stdout() {
  write_all(log_fd_, pending_);
  char chunk[4096];
  for (;;) {
    const ssize_t n = read(stdout_fd_, chunk, sizeof chunk);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return;
    write_all(log_fd_, std::string_view(chunk, static_cast<std::size_t>(n)));
  }
}

void ChildProcess::reap(int status) {
  exited_ = true;
  status_ = status;
}

bool ChildProcess::running() {
  if (exited_) return false;
  int status = 0;
  const pid_t rc = waitpid(pid_, &status, WNOHANG);
  if (rc == pid_) reap(status);
  return !exited_;
}

bool ChildProcess::wait_exit(double timeout_s) {
  const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(timeout_s));
  while (running()) {
    if (seconds_left(deadline) <= 0) return false;
    usleep(20000);
  }
  return true;
}

void ChildProcess::send(int signal_number) {
  if (!exited_) kill(pid_, signal_number);
}

std::string ChildProcess::stop(double grace_s) {
  if (running()) {
    send(SIGTERM);
    if (!wait_exit(grace_s)) {
      send(SIGKILL);
      wait_exit(5.0);
    }
  }
  return describe_exit();
}

std::optional<int> ChildProcess::exit_code() const {
  if (!exited_ || !WIFEXITED(status_)) return std::nullopt;
  return WEXITSTATUS(status_);
}

std::string ChildProcess::describe_exit() const {
  if (!exited_) return "running";
  if (WIFEXITED(status_)) return "exit " + std::to_string(WEXITSTATUS(status_));
  if (WIFSIGNALED(status_)) return "killed by signal " + std::to_string(WTERMSIG(status_));
  return "ended";
}

std::string find_program(const std::string& name, const std::string& relative_in_build) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  std::string beside;
  if (!ec) {
    // pelletctl lives at BUILD/tools/pelletctl/pelletctl.
    const fs::path candidate = self.parent_path().parent_path().parent_path() / relative_in_build;
    beside = candidate.string();
    if (access(beside.c_str(), X_OK) == 0) return beside;
  }
  if (const char* path = std::getenv("PATH")) {
    std::string_view rest(path);
    while (!rest.empty()) {
      const auto colon = rest.find(':');
      const std::string dir(rest.substr(0, colon));
      rest = colon == std::string_view::npos ? std::string_view{} : rest.substr(colon + 1);
      const std::string candidate = (dir.empty() ? std::string(".") : dir) + "/" + name;
      if (access(candidate.c_str(), X_OK) == 0) return candidate;
    }
  }
  throw DeviceError(name + " not found (looked for " + (beside.empty() ? relative_in_build : beside) +
                    " and in PATH); build it first: cmake --build BUILD --target " + name);
}

}  // namespace pelletcell::cli
