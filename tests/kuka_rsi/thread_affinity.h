#pragma once
// What the kernel says about this process's threads, for the pinning tests: the CPUs a thread
// may run on (/proc/self/task/<tid>/status, Cpus_allowed_list) found by the name the driver gives
// it (pthread_setname_np: "rsi", "rsi-standby"), not what the driver reports about itself.
#include <sched.h>

#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace rsi_test {

// The Cpus_allowed_list line of a /proc status file ("0", "1", "0-1"); "" when it has none.
inline std::string cpus_allowed_list(const std::filesystem::path& status_file) {
  std::ifstream status(status_file);
  constexpr std::string_view kKey = "Cpus_allowed_list:";
  for (std::string line; std::getline(status, line);) {
    if (line.rfind(kKey, 0) != 0) continue;
    const auto value = line.find_first_not_of(" \t", kKey.size());
    return value == std::string::npos ? "" : line.substr(value);
  }
  return "";
}

// Cpus_allowed_list of every thread of this process named `name`.
inline std::vector<std::string> allowed_cpus_of_threads_named(const std::string& name) {
  std::vector<std::string> out;
  for (const auto& task : std::filesystem::directory_iterator("/proc/self/task")) {
    std::ifstream comm(task.path() / "comm");
    std::string thread_name;
    if (std::getline(comm, thread_name) && thread_name == name) out.push_back(cpus_allowed_list(task.path() / "status"));
  }
  return out;
}

// The one thread named `name`; nullopt when there is none or more than one.
inline std::optional<std::string> allowed_cpus_of_thread(const std::string& name) {
  const auto all = allowed_cpus_of_threads_named(name);
  if (all.size() != 1) return std::nullopt;
  return all.front();
}

// The CPUs of the process's main thread (what an unpinned thread inherits).
inline std::string allowed_cpus_of_process() { return cpus_allowed_list("/proc/self/status"); }

// Two CPUs this process may run on, or nullopt on a one-CPU machine.
inline std::optional<std::pair<int, int>> two_usable_cpus() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof(set), &set) != 0) return std::nullopt;
  std::vector<int> cpus;
  for (int cpu = 0; cpu < CPU_SETSIZE && cpus.size() < 2; ++cpu) {
    if (CPU_ISSET(cpu, &set)) cpus.push_back(cpu);
  }
  if (cpus.size() < 2) return std::nullopt;
  return std::pair{cpus[0], cpus[1]};
}

// A CPU number this process may not run on (the machine lacks it or the cpuset excludes it).
inline std::optional<int> unusable_cpu() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof(set), &set) != 0) return std::nullopt;
  for (int cpu = CPU_SETSIZE - 1; cpu >= 0; --cpu) {
    if (!CPU_ISSET(cpu, &set)) return cpu;
  }
  return std::nullopt;
}

}  // namespace rsi_test
