#pragma once
// Shared set-up for the driver-vs-simulated-robot tests: a driver on an ephemeral loopback port,
// a simulated controller sending to it, and polling helpers (no timed assertions: every wait
// has a generous deadline and the assertion is on the state reached, not on the time taken).
#include <atomic>
#include <chrono>
#include <thread>

#include "hal/kuka_rsi/rsi_driver.h"
#include "sim_hal/robot/sim_robot.h"

namespace rsi_test {

using namespace pelletcell;
using namespace pelletcell::rsi;
using namespace pelletcell::sim;

inline RsiDriverSettings driver_settings() {
  RsiDriverSettings s;
  s.listen_address = "127.0.0.1";
  s.port = 0;
  // SCHED_FIFO where permitted (root, CI here): the machine is shared with parallel builds.
  s.realtime = true;
  // 200 ms, as in the sim cell: longer than the ~100 ms for which this VM stops a vCPU under load
  // (docs/BENCHMARKS.md, RSI link), which with 10 cycles (40 ms) was a link loss mid-move. The
  // link-loss tests set their own, shorter value.
  s.link_lost_cycles = 50;
  s.rsi_timeout_cycles = 100;
  return s;
}

inline SimRobotConfig robot_config(std::uint16_t sensor_port) {
  SimRobotConfig c;
  c.sensor_port = sensor_port;
  c.realtime = true;
  return c;
}

template <typename Predicate>
bool wait_until(Predicate&& predicate, double timeout_s = 5.0) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < deadline) {
    if (predicate()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return predicate();
}

inline bool wait_cycles(const SimRobot& robot, std::uint64_t cycles, double timeout_s = 10.0) {
  const std::uint64_t target = robot.counters().cycles + cycles;
  return wait_until([&] { return robot.counters().cycles >= target || !robot.running(); }, timeout_s);
}

// Holds a fixed correction, reached by a minimum-jerk blend over `blend_cycles` (smooth, so the
// simulated robot never trips), and remembers what it saw.
class BlendHandler : public RsiCycleHandler {
 public:
  explicit BlendHandler(Six target = {}, int blend_cycles = 250) : target_(target), blend_cycles_(blend_cycles) {}
  void on_cycle(const RsiCycle& cycle, RsiCommand& command) noexcept override {
    if (cycle.cycle_in_session == 0) session_starts.fetch_add(1);
    cycles.fetch_add(1);
    const double tau = std::min(1.0, static_cast<double>(cycle.cycle_in_session) / blend_cycles_);
    const double s = tau * tau * tau * (10 - 15 * tau + 6 * tau * tau);
    for (std::size_t k = 0; k < 6; ++k) command.cart_correction[k] = target_[k] * s;
    command.stop = stop.load();
    if (jump_mm.load() != 0) command.cart_correction[0] += jump_mm.load();
  }
  std::atomic<int> session_starts{0};
  std::atomic<std::uint64_t> cycles{0};
  std::atomic<bool> stop{false};
  std::atomic<double> jump_mm{0};

 private:
  Six target_;
  int blend_cycles_;
};

}  // namespace rsi_test
