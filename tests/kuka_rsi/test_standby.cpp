// The standby reply against the simulated controller over loopback: the RSI thread is stopped
// for 20 ms (a test hook, as a stopped vCPU would stop it) in the middle of a move. With the
// standby the robot gets a reply in time for every telegram of the stop; without it, it counts
// the lates. Either way the correction it applies never jumps: steps stay within one cycle at
// speed and the speed changes by at most one step per cycle (it pauses, it never doubles).
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

#include "tests/kuka_rsi/rsi_test_support.h"

using namespace rsi_test;

namespace {
constexpr double kStep = 0.2;  // mm per cycle at full speed (50 mm/s)

// X advances one step per on_cycle() call, reaching full speed over 50 cycles.
class RampHandler : public RsiCycleHandler {
 public:
  void on_cycle(const RsiCycle& cycle, RsiCommand& command) noexcept override {
    if (cycle.cycle_in_session == 0) n_ = 0, x_ = 0;
    ++n_;
    x_ += kStep * std::min(1.0, static_cast<double>(n_) / 50.0);
    command.cart_correction[0] = x_;
    cycles.fetch_add(1);
  }
  std::atomic<std::uint64_t> cycles{0};

 private:
  std::uint64_t n_ = 0;  // RSI thread only
  double x_ = 0;
};

struct StallRun {
  std::uint64_t lates_in_stall = 0;   // robot-side lates from the stall until 10 cycles after it
  std::size_t standby_answered = 0;   // telegrams the standby answered
  std::size_t standby_in_time = 0;    // of those, in time at the robot
  double max_step_mm = 0, max_speed_change_mm = 0;
  SimStopReason stop = SimStopReason::none;
};

StallRun run_with_stall(bool standby) {
  RampHandler handler;
  RsiDriver driver;
  auto settings = driver_settings();
  settings.standby_reply = standby;
  driver.configure(settings);
  SimRobot robot(robot_config(driver.bound_port()));
  driver.activate(&handler);
  robot.start();
  REQUIRE(wait_cycles(robot, 100));
  const auto before = robot.counters().cycles;
  driver.stall_rsi_thread_for_test(20);
  REQUIRE(wait_cycles(robot, 60));
  robot.stop();
  const auto status = driver.status();
  driver.deactivate();

  StallRun r;
  r.stop = robot.counters().stop_reason;
  const auto record = robot.record();
  const auto log = driver.recent_cycles(512);
  for (std::size_t i = 0; i < record.size(); ++i) {
    if (i >= before && i < before + 20 && !record[i].reply_in_time) ++r.lates_in_stall;
    if (i >= 1) r.max_step_mm = std::max(r.max_step_mm, std::fabs(record[i].correction[0] - record[i - 1].correction[0]));
    if (i >= 2) {
      const double speed_change = (record[i].correction[0] - record[i - 1].correction[0]) -
                                  (record[i - 1].correction[0] - record[i - 2].correction[0]);
      r.max_speed_change_mm = std::max(r.max_speed_change_mm, std::fabs(speed_change));
    }
  }
  for (const auto& e : log) {
    if (!e.standby) continue;
    ++r.standby_answered;
    const auto it = std::find_if(record.begin(), record.end(), [&](const SimCycleRecord& c) { return c.ipoc == e.ipoc; });
    if (it != record.end() && it->reply_in_time) ++r.standby_in_time;
  }
  CHECK(status.counters.standby_replies == r.standby_answered);
  return r;
}
}  // namespace

TEST_CASE("a 20 ms stop of the RSI thread: the standby answers in time and the correction does not jump") {
  const auto r = run_with_stall(true);
  CHECK(r.stop == SimStopReason::stopped_by_caller);
  CHECK(r.standby_answered >= 3);  // 5 telegrams in 20 ms, each unread 2 ms after its receipt
  CHECK(r.standby_in_time == r.standby_answered);
  CHECK(r.lates_in_stall == 0);
  CHECK(r.max_step_mm <= kStep + 1e-9);
  CHECK(r.max_speed_change_mm <= kStep + 1e-9);
}

TEST_CASE("the same stop without the standby costs the robot late cycles, and still no jump") {
  const auto r = run_with_stall(false);
  CHECK(r.stop == SimStopReason::stopped_by_caller);
  CHECK(r.standby_answered == 0);
  CHECK(r.lates_in_stall >= 3);  // the test above would see them too if the standby did nothing
  CHECK(r.max_step_mm <= kStep + 1e-9);
  CHECK(r.max_speed_change_mm <= kStep + 1e-9);
}
