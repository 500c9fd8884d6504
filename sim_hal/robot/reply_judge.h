#pragma once
// How the simulated controller judges the sensor's reply to one telegram, kept apart from the
// socket loop so that it can be tested with scripted times (tests/kuka_rsi/test_reply_judge.cpp).
//
// A KR C4 sends telegram k at its IPO tick (an RTOS clock, microseconds of jitter) and takes the
// reply if it is there when it reads at the next tick: the sensor gets one cycle from the send.
// The simulated controller is a Linux thread that a VM can stop for ~100 ms, so its telegram may
// leave late and it may read a reply long after the kernel received it. It therefore judges by
//  - the reply's kernel receipt stamp (SO_TIMESTAMPNS), not by when the thread read it, and
//  - a deadline of one cycle from when the telegram actually left the controller (before any
//    injected network delay), not from the nominal tick: the sensor gets the KR C4's full cycle.
// The controller waits for an unanswered telegram until that deadline before it builds the next
// one (whose Delay must say whether this reply made it); that wait is the sensor's, so a telegram
// that leaves right after it is not counted as the controller's own lateness.
// Delay, Timeout and HOLDON act on these sensor-side lates (not `in_time`). The controller's own
// overruns (a telegram that left more than the tolerance after the time it could have left) are
// counted apart, with the ticks of its clock that passed meanwhile. The old rule (reply before
// the next nominal tick) is evaluated alongside, for comparison with figures measured before.
#include <cstdint>

namespace pelletcell::sim {

struct ReplyJudgeSettings {
  std::int64_t cycle_ns = 4'000'000;
  std::int64_t on_time_tolerance_ns = 500'000;
};

struct CycleVerdict {
  bool in_time = false;               // a reply with this IPOC arrived within a cycle of the send
  bool in_time_by_next_tick = false;  // the old rule: it arrived before the next nominal tick
  bool controller_late = false;       // the telegram left > tolerance late on the controller's account
  std::uint64_t missed_ticks = 0;     // ticks of its clock that passed while the controller was stalled
  std::int64_t send_lateness_ns = 0;  // left this long after the nominal tick (waits included)
  std::int64_t own_lateness_ns = 0;   // left this long after it could have (the controller's stall)
  std::int64_t reply_ns = -1;         // the good reply's receipt - the telegram's leaving; -1: none
};

class ReplyJudge {
 public:
  explicit ReplyJudge(ReplyJudgeSettings settings) : s_(settings) {}

  // The telegram of the tick at `tick_ns` left the controller at `leave_ns` (or would have, when
  // it is lost on the way). Opens its reply window.
  void telegram(std::uint64_t ipoc, std::int64_t tick_ns, std::int64_t leave_ns) {
    ipoc_ = ipoc;
    tick_ns_ = tick_ns;
    leave_ns_ = leave_ns;
    earliest_ns_ = tick_ns > last_end_ns_ ? tick_ns : last_end_ns_;
    reply_arrival_ns_ = -1;
    open_ = true;
  }

  // Whether a reply with `ipoc` that the kernel received at `arrival_ns` answers the open
  // telegram in time (and is the first to do so).
  bool answers(std::uint64_t ipoc, std::int64_t arrival_ns) const {
    return open_ && reply_arrival_ns_ < 0 && ipoc == ipoc_ && arrival_ns <= deadline_ns();
  }
  void accept(std::int64_t arrival_ns) { reply_arrival_ns_ = arrival_ns; }
  bool answered() const { return reply_arrival_ns_ >= 0; }

  std::int64_t deadline_ns() const { return leave_ns_ + s_.cycle_ns; }
  // Until when the controller collects replies: the next tick once answered, else the deadline.
  std::int64_t window_end_ns() const { return answered() ? tick_ns_ + s_.cycle_ns : deadline_ns(); }

  // Closes the window (once the socket was drained at or after window_end_ns()) and judges the
  // cycle. The next telegram could leave at the next tick, or once this window ended: when the
  // reply came (a controller behind its clock) or at the deadline (no reply). What the thread
  // took beyond that is its own lateness.
  CycleVerdict close() {
    CycleVerdict v;
    v.send_lateness_ns = leave_ns_ - tick_ns_;
    v.own_lateness_ns = leave_ns_ - earliest_ns_;
    if (v.own_lateness_ns > s_.on_time_tolerance_ns) {
      v.controller_late = true;
      v.missed_ticks = static_cast<std::uint64_t>((v.own_lateness_ns - s_.on_time_tolerance_ns) / s_.cycle_ns) + 1;
    }
    v.in_time = answered();
    if (v.in_time) {
      v.reply_ns = reply_arrival_ns_ - leave_ns_;
      v.in_time_by_next_tick = reply_arrival_ns_ < tick_ns_ + s_.cycle_ns;
    }
    const std::int64_t next_tick_ns = tick_ns_ + s_.cycle_ns;
    last_end_ns_ = !v.in_time ? deadline_ns() : (reply_arrival_ns_ > next_tick_ns ? reply_arrival_ns_ : next_tick_ns);
    open_ = false;
    return v;
  }

 private:
  ReplyJudgeSettings s_;
  std::uint64_t ipoc_ = 0;
  std::int64_t tick_ns_ = 0, leave_ns_ = 0, earliest_ns_ = 0, last_end_ns_ = 0;
  std::int64_t reply_arrival_ns_ = -1;
  bool open_ = false;
};

}  // namespace pelletcell::sim
