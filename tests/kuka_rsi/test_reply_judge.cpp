// The simulated controller's judgement of a reply (sim_hal/robot/reply_judge.h) with scripted
// times: a telegram's send, its nominal tick and the kernel's receipt of the reply are given, so
// every verdict is known in advance.
#include <catch2/catch.hpp>

#include "sim_hal/robot/reply_judge.h"

using pelletcell::sim::CycleVerdict;
using pelletcell::sim::ReplyJudge;

namespace {
constexpr std::int64_t kMs = 1'000'000, kUs = 1'000;
constexpr std::int64_t kCycle = 4 * kMs;

ReplyJudge judge() { return ReplyJudge({kCycle, 500 * kUs}); }

// One cycle: telegram `ipoc` of the tick at `tick` leaves at `leave`; a reply to `reply_ipoc`
// arrives at `arrival` (none when < 0). Returns the verdict.
CycleVerdict cycle(ReplyJudge& j, std::uint64_t ipoc, std::int64_t tick, std::int64_t leave, std::int64_t arrival,
                   std::uint64_t reply_ipoc = 0) {
  j.telegram(ipoc, tick, leave);
  if (arrival >= 0 && j.answers(reply_ipoc ? reply_ipoc : ipoc, arrival)) j.accept(arrival);
  return j.close();
}
}  // namespace

TEST_CASE("a reply counts when the kernel received it within a cycle of the telegram's send") {
  auto j = judge();
  SECTION("on time, answered after 150 us") {
    const auto v = cycle(j, 100, 0, 20 * kUs, 170 * kUs);
    CHECK(v.in_time);
    CHECK(v.in_time_by_next_tick);
    CHECK_FALSE(v.controller_late);
    CHECK(v.missed_ticks == 0);
    CHECK(v.reply_ns == 150 * kUs);
  }
  SECTION("the telegram left 0.3 ms late and the reply came 3.9 ms after it: in time, late by the old rule") {
    const auto v = cycle(j, 100, 0, 300 * kUs, 300 * kUs + 3900 * kUs);
    CHECK(v.in_time);
    CHECK_FALSE(v.in_time_by_next_tick);  // it arrived 0.2 ms after the next tick
    CHECK_FALSE(v.controller_late);       // 0.3 ms is within the 0.5 ms tolerance
  }
  SECTION("a reply 4.1 ms after the send is late: the sensor's") {
    const auto v = cycle(j, 100, 0, 20 * kUs, 20 * kUs + 4100 * kUs);
    CHECK_FALSE(v.in_time);
    CHECK_FALSE(v.in_time_by_next_tick);
    CHECK_FALSE(v.controller_late);
    CHECK(v.reply_ns == -1);
  }
  SECTION("exactly one cycle after the send still counts") {
    CHECK(cycle(j, 100, 0, 0, kCycle).in_time);
  }
  SECTION("a reply with another IPOC does not answer it") {
    const auto v = cycle(j, 100, 0, 0, 100 * kUs, 96);
    CHECK_FALSE(v.in_time);
  }
  SECTION("no reply at all") {
    CHECK_FALSE(cycle(j, 100, 0, 0, -1).in_time);
  }
}

TEST_CASE("only the first good reply is taken, and only while the window is open") {
  auto j = judge();
  j.telegram(100, 0, 0);
  CHECK(j.answers(100, 100 * kUs));
  j.accept(100 * kUs);
  CHECK(j.answered());
  CHECK_FALSE(j.answers(100, 200 * kUs));  // a second reply to the same IPOC
  const auto v = j.close();
  CHECK(v.reply_ns == 100 * kUs);
  CHECK_FALSE(j.answers(100, 300 * kUs));  // closed
}

TEST_CASE("the controller waits for an unanswered telegram until a cycle after its send") {
  auto j = judge();
  j.telegram(100, 0, 300 * kUs);
  CHECK(j.deadline_ns() == 4300 * kUs);
  CHECK(j.window_end_ns() == 4300 * kUs);  // not the next tick: the reply may still come in time
  j.accept(1 * kMs);
  CHECK(j.window_end_ns() == kCycle);  // answered: back to the clock
}

TEST_CASE("a reply the stalled controller reads late counts by its receipt stamp") {
  auto j = judge();
  // The controller sent on time, then its thread stopped for 100 ms; the reply arrived after
  // 120 us. Reading it at 100 ms changes nothing: the verdict takes the stamp.
  j.telegram(100, 0, 10 * kUs);
  REQUIRE(j.answers(100, 130 * kUs));
  j.accept(130 * kUs);
  const auto v = j.close();
  CHECK(v.in_time);
  CHECK(v.in_time_by_next_tick);
  // The next telegram (tick 4 ms) leaves at 100 ms: the controller's own overrun of 96 ms, which
  // took the ticks 4, 8, ..., 96 ms: 24 of them.
  const auto next = cycle(j, 104, kCycle, 100 * kMs, 100 * kMs + 150 * kUs);
  CHECK(next.controller_late);
  CHECK(next.missed_ticks == 24);
  CHECK(next.own_lateness_ns == 96 * kMs);
  CHECK(next.in_time);                    // the sensor answered within a cycle of the send
  CHECK_FALSE(next.in_time_by_next_tick);  // the old rule: the next tick (8 ms) had long passed
}

TEST_CASE("catching up after its own stall, the controller's telegrams are not its overruns again") {
  auto j = judge();
  // Tick 0 leaves 96 ms late (overrun). The ticks after it are behind the clock too, but each
  // leaves right after the previous reply came: they are judged normally and are on time.
  auto v = cycle(j, 100, 0, 96 * kMs, 96 * kMs + 100 * kUs);
  CHECK(v.controller_late);
  CHECK(v.missed_ticks == 24);
  std::int64_t t = 96 * kMs + 100 * kUs;
  for (int k = 1; k <= 20; ++k) {
    const std::int64_t leave = t + 30 * kUs;
    v = cycle(j, 100 + 4 * static_cast<std::uint64_t>(k), k * kCycle, leave, leave + 120 * kUs);
    INFO("catch-up telegram " << k);
    CHECK(v.in_time);
    CHECK_FALSE(v.controller_late);
    CHECK(v.missed_ticks == 0);
    CHECK(v.send_lateness_ns > 10 * kMs);  // still behind the nominal clock
    CHECK_FALSE(v.in_time_by_next_tick);   // which the old rule held against the sensor
    t = leave + 120 * kUs;
  }
  // A catch-up telegram that gets no reply is the sensor's late: it had a full cycle.
  v = cycle(j, 200, 25 * kCycle, t + 30 * kUs, -1);
  CHECK_FALSE(v.in_time);
  CHECK_FALSE(v.controller_late);
}

TEST_CASE("waiting until the deadline for a late reply is not the controller's own lateness") {
  auto j = judge();
  // No reply to tick 0 (left at 0.4 ms): the controller waits until 4.4 ms. Tick 4 ms's telegram
  // then leaves at 4.45 ms, 0.45 ms after its tick but 50 us after it could: on time.
  auto v = cycle(j, 100, 0, 400 * kUs, -1);
  CHECK_FALSE(v.in_time);
  v = cycle(j, 104, kCycle, 4450 * kUs, 4600 * kUs);
  CHECK_FALSE(v.controller_late);
  CHECK(v.own_lateness_ns == 50 * kUs);
  CHECK(v.send_lateness_ns == 450 * kUs);
  // Ten unanswered cycles in a row: each leaves just after the previous deadline. The controller
  // slips behind its clock by what its thread adds each time, never counted as its overrun.
  j = judge();
  std::int64_t leave = 100 * kUs;
  for (int k = 0; k < 10; ++k) {
    v = cycle(j, 100 + 4 * static_cast<std::uint64_t>(k), k * kCycle, leave, -1);
    CHECK_FALSE(v.in_time);
    CHECK_FALSE(v.controller_late);
    leave = leave + kCycle + 80 * kUs;
  }
  // A real stall while waiting (the thread reads at +100 ms) is the controller's again.
  v = cycle(j, 140, 10 * kCycle, leave + 100 * kMs, -1);
  CHECK(v.controller_late);
}

TEST_CASE("a telegram lost or delayed on the way keeps the deadline from when it left the controller") {
  auto j = judge();
  // delay_telegram stands for the network: the telegram left at 10 us, reached the sensor at
  // 3.5 ms and was answered at 3.7 ms: in time. Answered at 4.2 ms: late, the sensor side's.
  CHECK(cycle(j, 100, 0, 10 * kUs, 3700 * kUs).in_time);
  const auto v = cycle(j, 104, kCycle, kCycle + 10 * kUs, kCycle + 4200 * kUs);
  CHECK_FALSE(v.in_time);
  CHECK_FALSE(v.controller_late);
}
