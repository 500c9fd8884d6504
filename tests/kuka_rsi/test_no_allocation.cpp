// Proves the RSI thread's steady-state cycle allocates nothing: global operator new/delete are
// replaced in this executable and count the allocations made on the RSI thread (recognised by
// a thread-local flag that the cycle handler sets on its first call) while counting is on.
// Faults are injected meanwhile so that the garbage / duplicate / reorder / late paths run too,
// and the hold path (a lost telegram makes the robot report Delay, and the driver resends).
#include <catch2/catch.hpp>

#include <cstdlib>
#include <new>

#include "tests/kuka_rsi/rsi_test_support.h"
#include "tests/support/thread_allocation_counter.h"

using namespace rsi_test;

namespace {
class MarkingHandler : public BlendHandler {
 public:
  MarkingHandler() : BlendHandler({2, -1, 0.5, 0.2, 0, 0}, 200) {}
  void on_cycle(const RsiCycle& cycle, RsiCommand& command) noexcept override {
    alloc_count::marked_thread = true;
    BlendHandler::on_cycle(cycle, command);
  }
};
}  // namespace

TEST_CASE("the counter sees allocations on a marked thread") {
  std::thread([] {
    alloc_count::marked_thread = true;
    alloc_count::counting = true;
    auto* p = new int(3);
    alloc_count::counting = false;
    delete p;
  }).join();
  CHECK(alloc_count::allocations.exchange(0) == 1);
}

TEST_CASE("the RSI cycle allocates nothing in steady state, faults included") {
  const int spin_us = GENERATE(0, 300);  // blocking in poll(), and the spin before the due telegram
  CAPTURE(spin_us);
  MarkingHandler handler;
  RsiDriver driver;
  auto settings = driver_settings();
  settings.spin_us = spin_us;
  driver.configure(settings);
  SimRobot robot(robot_config(driver.bound_port()));
  driver.activate(&handler);
  robot.start();
  // Past the first page-fault sample (taken every 256 replies), so the window below compares two.
  REQUIRE(wait_cycles(robot, 300));
  REQUIRE(handler.cycles.load() > 256);

  alloc_count::allocations = 0;
  alloc_count::counting = true;
  const auto before = driver.status();
  const auto replies_before = before.counters.replies;
  robot.inject(SimFault::garbage, 20);
  robot.inject(SimFault::duplicate, 20);
  robot.inject(SimFault::reorder, 20);
  robot.inject(SimFault::drop_telegram, 5);
  REQUIRE(wait_cycles(robot, 400));
  alloc_count::counting = false;

  const auto status = driver.status();
  CHECK(status.counters.replies - replies_before >= 350);
  CHECK(status.counters.garbage >= 20);
  CHECK(status.counters.held_cycles > before.counters.held_cycles);  // the hold path ran too
  CHECK(alloc_count::allocations.load() == 0);
  // With every page locked (mlockall, when permitted) the steady state does not fault either.
  if (status.memory_locked) CHECK(status.counters.page_faults == before.counters.page_faults);
  robot.stop();
  driver.deactivate();
}

TEST_CASE("the standby's replies allocate nothing, nor the RSI thread's around them") {
  MarkingHandler handler;
  RsiDriver driver;
  auto settings = driver_settings();
  settings.standby_reply = true;
  settings.on_standby_thread_start = [] { alloc_count::marked_thread = true; };
  driver.configure(settings);
  SimRobot robot(robot_config(driver.bound_port()));
  driver.activate(&handler);
  REQUIRE(driver.status().standby_running);
  robot.start();
  REQUIRE(wait_cycles(robot, 300));

  alloc_count::allocations = 0;
  alloc_count::counting = true;
  const auto before = driver.status().counters;
  robot.inject(SimFault::garbage, 20);
  robot.inject(SimFault::duplicate, 20);
  for (int i = 0; i < 4; ++i) {  // the standby stands in for the stopped RSI thread 4 times
    driver.stall_rsi_thread_for_test(20);
    REQUIRE(wait_cycles(robot, 50));
  }
  alloc_count::counting = false;

  const auto after = driver.status().counters;
  CHECK(after.standby_replies - before.standby_replies >= 8);
  CHECK(after.garbage >= 20);
  CHECK(alloc_count::allocations.load() == 0);
  robot.stop();
  driver.deactivate();
}
