// Reply latency and late replies of the RSI driver against the simulated robot over loopback
// UDP, first on a quiet machine (baseline) and then while child processes load every CPU.
//   bench_rsi_latency [--cycles N] [--baseline-cycles N] [--load-processes N] [--no-realtime]
//                     [--driver-cpu N] [--robot-cpu N] [--spin-us N] [--robot-spin-us N] [--compare]
//                     [--show-late N] [--standby] [--standby-after-us N]
// --compare runs the loaded case four times: nothing pinned, driver and robot pinned to
// different CPUs, + the driver spinning before the due telegram, + the simulated controller
// spinning before its tick. A cycle is late when no reply with its IPOC reached the simulated
// controller's socket (kernel receipt stamp) within a cycle of the telegram's send (ReplyJudge,
// sim_hal/robot/reply_judge.h): the sensor side's lates, listed with what the driver saw of them.
// The simulated controller's own stalls (a KR C4's clock has none) are counted apart: telegrams
// it sent late and the ticks those stalls took. The old count (no reply before the next nominal
// tick, which after a stall of the controller's thread no reply could make) is printed beside.
// --standby: the driver's standby reply on (RsiDriverSettings::standby_reply; pinned to the
// CPU the driver is not pinned to, unpinned when the driver is not) in every run.
// --standby-after-us N: how long a telegram stays unread before the standby answers it (default
// 2000, the cell config's robot.rsi_standby_after_us); its replies come that late and make the
// p99.9 of the reply latency, so this is the knob to measure that tail against.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "hal/kuka_rsi/rsi_driver.h"
#include "sim_hal/robot/sim_robot.h"

using namespace pelletcell;

namespace {

struct Options {
  std::uint64_t cycles = 50000, baseline_cycles = 5000;
  int load_processes = static_cast<int>(std::thread::hardware_concurrency());
  bool realtime = true;
  int driver_cpu = -1, robot_cpu = -1, spin_us = 0, robot_spin_us = 0;
  bool compare = false;
  bool standby = false;
  int standby_after_us = 2000;  // RsiDriverSettings' default
  int show_late = 10;
};

struct Variant {
  std::string name;
  int driver_cpu, robot_cpu, spin_us, robot_spin_us;
};

struct Row {
  std::string name;
  int standby_after_us = 0;
  sim::SimRobotCounters robot;
  rsi::RsiStatus driver;
  double round_trip_p999_us = 0, round_trip_max_us = 0;  // as the robot saw it (kernel stamps)
  std::vector<std::string> driver_late;  // one line per run of consecutive lates, robot on time
  std::uint64_t driver_late_in_stalls = 0;  // of those, lates in runs of >= kStallCycles
  std::uint64_t driver_stalls = 0;
};

// A run of this many consecutive lates (20 ms at 4 ms) with the robot on time is no slow cycle:
// the driver's thread was not running at all (the wake-up latency shows how long).
constexpr std::size_t kStallCycles = 5;

std::vector<pid_t> start_load(int processes) {
  std::vector<pid_t> children;
  for (int i = 0; i < processes; ++i) {
    const pid_t pid = fork();
    if (pid == 0) {
      volatile std::uint64_t x = 0;
      while (true) x = x * 6364136223846793005ULL + 1442695040888963407ULL;
    }
    if (pid > 0) children.push_back(pid);
  }
  return children;
}

void stop_load(const std::vector<pid_t>& children) {
  for (const pid_t pid : children) kill(pid, SIGKILL);
  for (const pid_t pid : children) waitpid(pid, nullptr, 0);
}

// One line for a run of consecutive late cycles [first, last] (indices into the record) that
// the robot sent on time, with the longest wait the driver's log shows around them.
std::string describe_episode(const std::vector<sim::SimCycleRecord>& record, std::size_t first, std::size_t last,
                             const std::vector<rsi::CycleLogEntry>& log) {
  const std::uint64_t ipoc0 = record[first].ipoc, ipoc1 = record[last].ipoc;
  std::int64_t max_wakeup_ns = -1, max_latency_ns = -1, max_sent_late_ns = 0;
  std::size_t answered = 0;
  for (const auto& e : log) {
    if (e.ipoc < ipoc0 || e.ipoc > ipoc1 + 8) continue;  // + the two telegrams after the episode
    max_wakeup_ns = std::max(max_wakeup_ns, e.wakeup_ns);
    max_latency_ns = std::max(max_latency_ns, e.latency_ns);
    if (e.ipoc <= ipoc1) ++answered;
  }
  for (std::size_t i = first; i <= last; ++i) max_sent_late_ns = std::max(max_sent_late_ns, record[i].own_lateness_ns);
  char line[320];
  std::snprintf(line, sizeof(line),
                "IPOC %llu..%llu: %zu late cycle(s), telegrams left <= %.0f us late by the controller's own stall; answered "
                "%zu of them; its longest wake-up there %.1f ms, longest receipt-to-reply %.1f ms",
                static_cast<unsigned long long>(ipoc0), static_cast<unsigned long long>(ipoc1), last - first + 1,
                static_cast<double>(max_sent_late_ns) / 1e3, answered, static_cast<double>(max_wakeup_ns) / 1e6,
                static_cast<double>(max_latency_ns) / 1e6);
  return line;
}

Row run(const std::string& name, std::uint64_t cycles, const Options& options, const Variant& variant) {
  rsi::RsiDriverSettings settings;
  settings.port = 0;
  settings.realtime = options.realtime;
  settings.cpu = variant.driver_cpu;
  settings.spin_us = variant.spin_us;
  settings.standby_reply = options.standby;
  settings.standby_after_us = options.standby_after_us;
  if (variant.driver_cpu >= 0) settings.standby_cpu = variant.driver_cpu == 0 ? 1 : 0;
  settings.cycle_log_size = cycles + 1000;  // keep every cycle for the attribution below
  rsi::RsiDriver driver;
  driver.configure(settings);
  sim::SimRobotConfig config;
  config.sensor_port = driver.bound_port();
  config.realtime = options.realtime;
  config.cpu = variant.robot_cpu;
  config.spin_us = variant.robot_spin_us;
  config.record_capacity = cycles + 1000;
  sim::SimRobot robot(config);
  driver.activate();
  robot.start();
  while (robot.running() && robot.counters().cycles < cycles) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  robot.stop();
  Row row;
  row.name = name;
  row.standby_after_us = settings.standby_after_us;
  row.driver = driver.status();
  driver.deactivate();
  row.robot = robot.counters();

  const auto record = robot.record();
  const auto log = driver.recent_cycles(settings.cycle_log_size);
  std::vector<double> round_trips;
  round_trips.reserve(record.size());
  const auto drivers_share = [&](std::size_t i) { return !record[i].reply_in_time; };
  for (std::size_t i = 0; i < record.size(); ++i) {
    if (record[i].reply_ns >= 0) round_trips.push_back(static_cast<double>(record[i].reply_ns) / 1e3);
    if (!drivers_share(i) || (i > 0 && drivers_share(i - 1))) continue;
    std::size_t last = i;
    while (last + 1 < record.size() && drivers_share(last + 1)) ++last;
    row.driver_late.push_back(describe_episode(record, i, last, log));
    if (last - i + 1 >= kStallCycles) {
      ++row.driver_stalls;
      row.driver_late_in_stalls += last - i + 1;
    }
  }
  if (!round_trips.empty()) {
    std::sort(round_trips.begin(), round_trips.end());
    row.round_trip_p999_us = round_trips[std::min(round_trips.size() - 1, round_trips.size() * 999 / 1000)];
    row.round_trip_max_us = round_trips.back();
  }
  return row;
}

std::string setup_text(const Row& r) {
  std::string s = r.driver.realtime_scheduling ? "FIFO" : "normal";
  if (r.driver.memory_locked) s += "+mlock";
  if (r.driver.pinned) s += "+pin";
  if (r.driver.standby_running) s += "+standby " + std::to_string(r.standby_after_us) + " us";
  s += " / ";
  s += r.robot.realtime_scheduling ? "FIFO" : "normal";
  if (r.robot.pinned) s += "+pin";
  return s;
}

double per_10k(std::uint64_t n, std::uint64_t cycles) {
  return cycles ? 1e4 * static_cast<double>(n) / static_cast<double>(cycles) : 0.0;
}

void print_table(const std::vector<Row>& rows) {
  std::printf("\n| run | driver / robot thread | cycles | late (no reply within a cycle of the send) | late per 10k | "
              "of it in driver-thread stalls >= 20 ms (stalls) | old rule: late (no reply before the next tick) | old per 10k | "
              "sim controller: telegrams sent late by its own stall | ticks those stalls took | its max own lateness ms | "
              "RSITimeouts | reply p50 us | p99 us | p99.9 us | max us | wake-up p99.9 us | wake-up max us | "
              "round trip at robot p99.9 us | max us | RT-thread page faults | standby replies |\n");
  std::printf("| --- | --- |");
  for (int i = 0; i < 20; ++i) std::printf(" ---: |");
  std::printf("\n");
  for (const auto& r : rows) {
    const auto& c = r.robot;
    const auto& l = r.driver.reply_latency;
    const auto& w = r.driver.wakeup_latency;
    std::printf("| %s | %s | %llu | %llu | %.2f | %llu (%llu) | %llu | %.2f | %llu | %llu | %.1f | %d | %.0f | %.0f | %.0f | %.0f | "
                "%.0f | %.0f | %.0f | %.0f | %llu | %llu |\n",
                r.name.c_str(), setup_text(r).c_str(), static_cast<unsigned long long>(c.cycles),
                static_cast<unsigned long long>(c.late_cycles), per_10k(c.late_cycles, c.cycles),
                static_cast<unsigned long long>(r.driver_late_in_stalls), static_cast<unsigned long long>(r.driver_stalls),
                static_cast<unsigned long long>(c.late_by_next_tick), per_10k(c.late_by_next_tick, c.cycles),
                static_cast<unsigned long long>(c.telegrams_sent_late), static_cast<unsigned long long>(c.controller_late_ticks),
                c.max_own_lateness_us / 1e3, c.stop_reason == sim::SimStopReason::rsi_timeout ? 1 : 0, l.p50_us, l.p99_us,
                l.p999_us, l.max_us, w.p999_us, w.max_us, r.round_trip_p999_us, r.round_trip_max_us,
                static_cast<unsigned long long>(r.driver.counters.page_faults),
                static_cast<unsigned long long>(r.driver.counters.standby_replies));
  }
}

bool parse(int argc, char** argv, Options& o) {
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    const bool has_value = i + 1 < argc;
    try {
      if (arg == "--cycles" && has_value) o.cycles = std::stoull(argv[++i]);
      else if (arg == "--baseline-cycles" && has_value) o.baseline_cycles = std::stoull(argv[++i]);
      else if (arg == "--load-processes" && has_value) o.load_processes = std::stoi(argv[++i]);
      else if (arg == "--driver-cpu" && has_value) o.driver_cpu = std::stoi(argv[++i]);
      else if (arg == "--robot-cpu" && has_value) o.robot_cpu = std::stoi(argv[++i]);
      else if (arg == "--spin-us" && has_value) o.spin_us = std::stoi(argv[++i]);
      else if (arg == "--robot-spin-us" && has_value) o.robot_spin_us = std::stoi(argv[++i]);
      else if (arg == "--show-late" && has_value) o.show_late = std::stoi(argv[++i]);
      else if (arg == "--no-realtime") o.realtime = false;
      else if (arg == "--compare") o.compare = true;
      else if (arg == "--standby") o.standby = true;
      else if (arg == "--standby-after-us" && has_value) o.standby_after_us = std::stoi(argv[++i]);
      else return false;
    } catch (const std::exception&) {
      return false;
    }
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  Options options;
  if (!parse(argc, argv, options)) {
    std::fprintf(stderr,
                 "usage: bench_rsi_latency [--cycles N] [--baseline-cycles N] [--load-processes N] [--no-realtime]\n"
                 "                         [--driver-cpu N] [--robot-cpu N] [--spin-us N] [--robot-spin-us N]\n"
                 "                         [--compare] [--show-late N] [--standby] [--standby-after-us N]\n");
    return 2;
  }
  if (options.standby_after_us <= 0 || options.standby_after_us >= 4000) {
    std::fprintf(stderr, "bench_rsi_latency: --standby-after-us must be > 0 and below the 4 ms cycle, got %d\n",
                 options.standby_after_us);
    return 2;
  }
  const Variant configured{"", options.driver_cpu, options.robot_cpu, options.spin_us, options.robot_spin_us};
  std::vector<Variant> loaded{configured};
  if (options.compare) {
    loaded = {{", nothing pinned, no spin", -1, -1, 0, 0},
              {", pinned 1 / 0", 1, 0, 0, 0},
              {", pinned 1 / 0, driver spins 200 us", 1, 0, 200, 0},
              {", pinned 1 / 0, both spin (driver 200, robot 300 us)", 1, 0, 200, 300}};
  }
  std::vector<Row> rows;
  rows.push_back(run("baseline (no extra load)", options.baseline_cycles, options, configured));
  const auto load = start_load(options.load_processes);
  for (const auto& v : loaded) {
    rows.push_back(run("loaded (" + std::to_string(load.size()) + " busy processes)" + v.name, options.cycles, options, v));
  }
  stop_load(load);

  print_table(rows);
  for (const auto& r : rows) {
    if (r.driver_late.empty()) continue;
    std::printf("\n%s: %zu run(s) of late cycles%s\n", r.name.c_str(), r.driver_late.size(),
                static_cast<int>(r.driver_late.size()) > options.show_late ? " (first ones)" : "");
    for (std::size_t i = 0; i < r.driver_late.size() && static_cast<int>(i) < options.show_late; ++i) {
      std::printf("  %s\n", r.driver_late[i].c_str());
    }
  }
  return 0;
}
