// pelletcell-sim-robot --sensor ADDR:PORT [--cycle 4|12] [--timeout N] [--total-timeout]
//   [--sentype NAME] [--start X,Y,Z,A,B,C] [--relative] [--holdon 0|1] [--empty-first]
//   [--duration S] [--realtime] [--cpu N] [--spin-us US]
// Runs one simulated RSI session until SIGINT/SIGTERM, --duration or a controller-side stop,
// then prints its counters as one JSON object. Exit 0 when stopped by us, 1 on a robot fault.
#include <sys/mman.h>

#include <cerrno>
#include <charconv>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <string>
#include <thread>
#include <vector>

#include "core/common/error.h"
#include "sim_hal/robot/sim_robot.h"

namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop.store(true); }

double number(const std::string& text, const char* what) {
  double value = 0;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || ptr != text.data() + text.size()) {
    throw pelletcell::ConfigError(std::string(what) + ": '" + text + "' is not a number");
  }
  return value;
}

std::vector<double> numbers(const std::string& text, const char* what) {
  std::vector<double> out;
  std::size_t start = 0;
  while (start <= text.size()) {
    const auto comma = text.find(',', start);
    out.push_back(number(text.substr(start, comma == std::string::npos ? std::string::npos : comma - start), what));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

int usage(const char* message) {
  std::cerr << "pelletcell-sim-robot: " << message
            << "\nusage: pelletcell-sim-robot --sensor ADDR:PORT [--cycle 4|12] [--timeout N] [--total-timeout]"
               " [--sentype NAME] [--start X,Y,Z,A,B,C] [--relative] [--holdon 0|1] [--empty-first]"
               " [--duration S] [--realtime] [--cpu N] [--spin-us US]\n";
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace pelletcell::sim;
  SimRobotConfig config;
  double duration_s = 0;
  bool have_sensor = false;
  try {
    for (int i = 1; i < argc; ++i) {
      const std::string arg = argv[i];
      auto value = [&]() -> std::string {
        if (i + 1 >= argc) throw pelletcell::ConfigError(arg + " needs a value");
        return argv[++i];
      };
      if (arg == "--sensor") {
        const std::string v = value();
        const auto colon = v.rfind(':');
        if (colon == std::string::npos) return usage("--sensor needs ADDR:PORT");
        config.sensor_address = v.substr(0, colon);
        const double port = number(v.substr(colon + 1), "--sensor port");
        if (port < 1 || port > 65535) return usage("--sensor port out of range");
        config.sensor_port = static_cast<std::uint16_t>(port);
        have_sensor = true;
      } else if (arg == "--cycle") {
        config.cycle_ms = static_cast<int>(number(value(), "--cycle"));
        if (config.cycle_ms != 4 && config.cycle_ms != 12) return usage("--cycle must be 4 or 12");
      } else if (arg == "--timeout") {
        config.timeout_cycles = static_cast<int>(number(value(), "--timeout"));
      } else if (arg == "--total-timeout") {
        config.timeout_counts_consecutive = false;
      } else if (arg == "--sentype") {
        config.sentype = value();
      } else if (arg == "--start") {
        const auto v = numbers(value(), "--start");
        if (v.size() != 6) return usage("--start needs X,Y,Z,A,B,C");
        config.start_pose = {v[0], v[1], v[2], v[3], v[4], v[5]};
      } else if (arg == "--relative") {
        config.absolute = false;
      } else if (arg == "--holdon") {
        config.holdon = number(value(), "--holdon") != 0;
      } else if (arg == "--empty-first") {
        config.empty_first_telegram = true;
      } else if (arg == "--duration") {
        duration_s = number(value(), "--duration");
      } else if (arg == "--realtime") {
        config.realtime = true;
      } else if (arg == "--cpu") {
        config.cpu = static_cast<int>(number(value(), "--cpu"));
      } else if (arg == "--spin-us") {
        config.spin_us = static_cast<int>(number(value(), "--spin-us"));
      } else {
        return usage(("unknown option " + arg).c_str());
      }
    }
    if (!have_sensor) return usage("--sensor is required");
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    // Like the driver: lock every page, or say why not (the robot thread checks SCHED_FIFO itself).
    if (config.realtime && mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
      std::cerr << "pelletcell-sim-robot: mlockall failed (" << std::strerror(errno) << "); pages may fault\n";
    }
    SimRobot robot(config);
    robot.start();
    const auto started = std::chrono::steady_clock::now();
    while (!g_stop.load() && robot.running()) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      if (duration_s > 0 && std::chrono::steady_clock::now() - started >= std::chrono::duration<double>(duration_s)) break;
    }
    robot.stop();
    const auto c = robot.counters();
    const auto pose = robot.tcp_pose();
    std::printf(
        "{\"stop_reason\":\"%s\",\"cycles\":%llu,\"good_replies\":%llu,\"late_cycles\":%llu,"
        "\"stale_replies\":%llu,\"bad_replies\":%llu,\"max_delay\":%lld,\"tick_overruns\":%llu,"
        "\"late_robot_late\":%llu,\"late_robot_on_time\":%llu,\"max_send_lateness_us\":%.0f,"
        "\"late_by_next_tick\":%llu,\"telegrams_sent_late\":%llu,\"controller_late_ticks\":%llu,"
        "\"realtime_scheduling\":%s,"
        "\"tcp\":[%.4f,%.4f,%.4f,%.4f,%.4f,%.4f]}\n",
        to_string(c.stop_reason), static_cast<unsigned long long>(c.cycles),
        static_cast<unsigned long long>(c.good_replies), static_cast<unsigned long long>(c.late_cycles),
        static_cast<unsigned long long>(c.stale_replies), static_cast<unsigned long long>(c.bad_replies),
        static_cast<long long>(c.max_delay), static_cast<unsigned long long>(c.tick_overruns),
        static_cast<unsigned long long>(c.late_robot_late), static_cast<unsigned long long>(c.late_robot_on_time),
        c.max_send_lateness_us, static_cast<unsigned long long>(c.late_by_next_tick),
        static_cast<unsigned long long>(c.telegrams_sent_late), static_cast<unsigned long long>(c.controller_late_ticks),
        c.realtime_scheduling ? "true" : "false", pose.x_mm,
        pose.y_mm, pose.z_mm, pose.a_deg, pose.b_deg, pose.c_deg);
    return c.stop_reason == SimStopReason::stopped_by_caller ? 0 : 1;
  } catch (const std::exception& e) {
    std::cerr << "pelletcell-sim-robot: " << e.what() << "\n";
    return 1;
  }
}
