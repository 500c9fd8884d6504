// The real-time RSI thread: wait for the robot's telegram, read everything queued, answer the
// newest one. No heap allocation, no logging, no lock in here (tests/kuka_rsi/test_no_allocation).
#include <poll.h>
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <sys/socket.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>

#include "hal/kuka_rsi/rsi_driver_impl.h"

namespace pelletcell::rsi {
namespace {

constexpr std::int64_t kNsPerS = 1'000'000'000;

std::int64_t realtime_ns() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * kNsPerS + ts.tv_nsec;
}

timespec to_timespec(std::int64_t ns) {
  return timespec{static_cast<time_t>(ns / kNsPerS), static_cast<long>(ns % kNsPerS)};
}

std::int64_t thread_page_faults() {
  rusage usage{};
  getrusage(RUSAGE_THREAD, &usage);
  return usage.ru_minflt + usage.ru_majflt;
}

// Without mlockall the first deep call would fault stack pages in during a cycle; touch them now.
[[gnu::noinline]] void prefault_stack() {
  constexpr std::size_t kBytes = 128 * 1024;
  [[maybe_unused]] volatile char stack[kBytes];
  for (std::size_t i = 0; i < kBytes; i += 4096) stack[i] = 0;
}

}  // namespace

std::int64_t monotonic_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * kNsPerS + ts.tv_nsec;
}

void RsiDriver::Impl::rsi_loop() {
  pthread_setname_np(pthread_self(), "rsi");  // for ps -L / top -H and the pinning test
  setup_realtime();
  prefault_stack();
  faults_at_start = thread_page_faults();
  thread_ready.store(true);
  const std::int64_t link_lost_ns =
      static_cast<std::int64_t>(settings.link_lost_cycles) * settings.cycle_ms * 1'000'000;
  while (running.load(std::memory_order_relaxed)) {
    if (const int ms = test_stall_ms.exchange(0, std::memory_order_relaxed); ms > 0) {
      const timespec pause = to_timespec(std::int64_t{ms} * 1'000'000);
      test_stalls_begun.fetch_add(1);
      nanosleep(&pause, nullptr);
      test_stalls_ended.fetch_add(1);
    }
    const bool ready = wait_for_telegram(link_lost_ns);
    if (!acquire_socket(kRsiThread)) {  // the standby is answering for us: a few tens of us
      const timespec pause = to_timespec(50'000);
      nanosleep(&pause, nullptr);
      continue;
    }
    if (acknowledge_requested.exchange(false) && state.load() == RsiState::faulted) {
      fault.store(RsiFault::none);
      have_last = false;
      state.store(RsiState::waiting_for_robot);
    }
    if (reset_requested.exchange(false)) reset_statistics_now();
    if ((ready || pending_slot >= 0) && drain_and_answer(false)) count_page_faults();
    check_link(monotonic_ns(), link_lost_ns);
    spin_have_last = have_last;
    spin_last_rx_ns = last_rx_ns;
    release_socket();
  }
}

void RsiDriver::Impl::setup_realtime() {
  if (settings.cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(settings.cpu, &set);
    affinity_errno.store(pthread_setaffinity_np(pthread_self(), sizeof(set), &set));
  }
  if (!settings.realtime) return;
  if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
    memory_locked.store(true);
  } else {
    mlock_errno.store(errno);
  }
  sched_param param{};
  param.sched_priority = settings.realtime_priority;
  const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param);
  int policy = 0;
  sched_param actual{};
  if (rc == 0 && pthread_getschedparam(pthread_self(), &policy, &actual) == 0 &&
      policy == SCHED_FIFO && actual.sched_priority == settings.realtime_priority) {
    realtime_ok.store(true);
  } else {
    realtime_errno.store(rc != 0 ? rc : EINVAL);
  }
}

// True when a datagram is waiting. With spin_us the thread is awake and polling when the
// telegram is due, so its receipt does not wait for the scheduler to wake us up.
bool RsiDriver::Impl::wait_for_telegram(std::int64_t link_lost_ns) {
  pollfd pfd{fd, POLLIN, 0};
  const std::int64_t spin_ns = std::int64_t{settings.spin_us} * 1000;
  if (spin_ns > 0 && spin_have_last && state.load(std::memory_order_relaxed) == RsiState::active) {
    const std::int64_t due = spin_last_rx_ns + std::int64_t{settings.cycle_ms} * 1'000'000;
    const std::int64_t sleep_ns = due - spin_ns - monotonic_ns();
    if (sleep_ns > 0 && sleep_ns < link_lost_ns) {
      const timespec timeout = to_timespec(sleep_ns);
      const int ready = ppoll(&pfd, 1, &timeout, nullptr);
      if (ready > 0) return true;  // early: no need to spin
      if (ready < 0 && errno != EINTR) {
        enter_fault(RsiFault::socket, "ppoll() failed on the RSI socket");
        return false;
      }
    }
    while (monotonic_ns() < due + spin_ns) {
      if (poll(&pfd, 1, 0) > 0) {
        spin_hits.add();
        return true;
      }
    }
    spin_misses.add();
  }
  const int ready = poll(&pfd, 1, settings.cycle_ms);
  if (ready < 0 && errno != EINTR) {
    enter_fault(RsiFault::socket, "poll() failed on the RSI socket");
    return false;
  }
  return ready > 0;
}

// Reads one datagram into receive_buffer / sources[slot]. t_rx is when the kernel received it
// (the read time when it could not tell): a telegram that waited in the socket keeps its true
// receipt time, for the pose history and for an honest reply latency.
bool RsiDriver::Impl::receive(int slot, std::size_t& size, std::int64_t& t_rx, std::int64_t& wakeup_ns) {
  iovec iov{receive_buffer.get(), kMaxTelegramBytes};
  alignas(cmsghdr) char control[CMSG_SPACE(sizeof(timespec))];
  msghdr message{};
  message.msg_name = &sources[static_cast<std::size_t>(slot)];
  message.msg_namelen = sizeof(sockaddr_in);
  message.msg_iov = &iov;
  message.msg_iovlen = 1;
  message.msg_control = control;
  message.msg_controllen = sizeof(control);
  const ssize_t n = recvmsg(fd, &message, MSG_DONTWAIT);
  if (n < 0) return false;
  const std::int64_t t_read = monotonic_ns();
  t_rx = t_read;
  for (cmsghdr* c = CMSG_FIRSTHDR(&message); c != nullptr; c = CMSG_NXTHDR(&message, c)) {
    if (c->cmsg_level != SOL_SOCKET || c->cmsg_type != SCM_TIMESTAMPNS) continue;
    timespec stamp{};
    std::memcpy(&stamp, CMSG_DATA(c), sizeof(stamp));
    // The kernel stamps CLOCK_REALTIME; the age is the same on both clocks.
    const std::int64_t age = realtime_ns() - (static_cast<std::int64_t>(stamp.tv_sec) * kNsPerS + stamp.tv_nsec);
    if (age >= 0 && age < kNsPerS) t_rx = t_read - age;  // else the wall clock was stepped
  }
  wakeup_ns = t_read - t_rx;
  wakeup_latency.add(wakeup_ns);
  size = static_cast<std::size_t>(n);
  return true;
}

// Reads every queued datagram and answers only the newest valid one: answering a stale
// telegram would make every following reply late. True when one was answered. A telegram the
// standby read but would not answer (pending_slot) is the first candidate.
bool RsiDriver::Impl::drain_and_answer(bool standby) {
  int newest = pending_slot;
  pending_slot = -1;
  int slot = newest >= 0 ? newest ^ 1 : 0;
  std::size_t size = 0;
  std::int64_t t_rx = 0, wakeup_ns = 0;
  while (receive(slot, size, t_rx, wakeup_ns)) {
    datagrams.add();
    auto& telegram = telegrams[static_cast<std::size_t>(slot)];
    const auto result = parse_rob(std::string_view(receive_buffer.get(), size), settings.names, telegram);
    if (result.status == ParseStatus::no_ipoc) {
      without_ipoc.add();
      continue;
    }
    if (!result.ok()) {
      garbage.add();
      ++unanswered_since_reply;
      continue;
    }
    if (newest >= 0) {
      const std::uint64_t kept = telegrams[static_cast<std::size_t>(newest)].ipoc, got = telegram.ipoc;
      if (got < kept && kept - got <= static_cast<std::uint64_t>(settings.reorder_window_ms)) {
        reordered.add();  // overtaken by a newer telegram already in hand
        continue;
      }
      stale_skipped.add();
      ++unanswered_since_reply;
      record_superseded(telegrams[static_cast<std::size_t>(newest)], receive_times[static_cast<std::size_t>(newest)]);
    }
    receive_times[static_cast<std::size_t>(slot)] = t_rx;
    receive_wakeups[static_cast<std::size_t>(slot)] = wakeup_ns;
    newest = slot;
    slot ^= 1;
  }
  if (newest < 0) return false;
  const auto k = static_cast<std::size_t>(newest);
  if (!answer(telegrams[k], receive_times[k], receive_wakeups[k], sources[k], standby)) {
    pending_slot = newest;
    return false;
  }
  unanswered_since_reply = 0;
  return true;
}

// A telegram superseded by a newer one in the socket goes unanswered, but its RIst and receipt
// stamp are as true as any: scan assembly interpolates over them (dropping them left a gap as
// long as the stall that queued them). Older than the last answered: a duplicate or reordered.
void RsiDriver::Impl::record_superseded(const RobTelegram& telegram, std::int64_t t_rx) {
  if (!telegram.has_actual_pose || (have_last && telegram.ipoc <= last_ipoc_local)) return;
  poses->push(t_rx, telegram.actual_pose);
}

// False only for the standby: it leaves a new session (or a link coming back) to the RSI thread.
bool RsiDriver::Impl::answer(const RobTelegram& telegram, std::int64_t t_rx, std::int64_t wakeup_ns,
                             const sockaddr_in& source, bool standby) {
  const RsiState current = state.load(std::memory_order_relaxed);
  const std::int64_t cycle_ns = static_cast<std::int64_t>(settings.cycle_ms) * 1'000'000;
  bool new_session = !have_last || current == RsiState::waiting_for_robot;
  if (have_last && !new_session) {
    if (telegram.ipoc == last_ipoc_local) {
      duplicates.add();
      return true;
    }
    if (telegram.ipoc < last_ipoc_local) {
      if (current != RsiState::link_lost &&
          last_ipoc_local - telegram.ipoc <= static_cast<std::uint64_t>(settings.reorder_window_ms)) {
        reordered.add();
        return true;
      }
      new_session = true;  // IPOC jumped back: the controller started a new RSI session
    } else {
      const std::uint64_t step_ms = telegram.ipoc - last_ipoc_local;
      const auto timeout_ms = static_cast<std::uint64_t>(settings.rsi_timeout_cycles) *
                              static_cast<std::uint64_t>(settings.cycle_ms);
      // Silent longer than the controller tolerates: the old session cannot still be running.
      if (current == RsiState::link_lost && step_ms >= timeout_ms) new_session = true;
      if (!new_session && step_ms > static_cast<std::uint64_t>(settings.cycle_ms)) {
        ipoc_gaps.add(step_ms / static_cast<std::uint64_t>(settings.cycle_ms) - 1);
      }
    }
  }
  if (standby && (new_session || current == RsiState::link_lost)) {
    standby_refused.add();
    return false;
  }
  if (new_session) {
    sessions.add();
    current_session.store(current_session.load(std::memory_order_relaxed) + 1);
    cycle_in_session = 0;
    command = RsiCommand{};
  } else if (telegram.ipoc - last_ipoc_local == static_cast<std::uint64_t>(settings.cycle_ms)) {
    // Only consecutive telegrams: the statistic is about the robot's send clock and the link.
    record_interval(t_rx - last_rx_ns, cycle_ns);
  }
  if (current != RsiState::faulted) state.store(RsiState::active, std::memory_order_relaxed);

  if (telegram.has_delay) {
    if (telegram.delay > 0) late_replies.add();
    if (telegram.delay > max_delay.load(std::memory_order_relaxed)) max_delay.store(telegram.delay, std::memory_order_relaxed);
    last_delay = telegram.delay;
  }
  if (telegram.has_actual_pose) {
    poses->push(t_rx, telegram.actual_pose);
    for (std::size_t k = 0; k < 6; ++k) last_pose[k].store(telegram.actual_pose[k], std::memory_order_relaxed);
  }

  const RsiCycle cycle{telegram, t_rx, current_session.load(std::memory_order_relaxed), cycle_in_session,
                       unanswered_since_reply};
  // The standby resends the command last sent, as is: it cannot have read this telegram while
  // the RSI thread was between reading one and sending its reply (socket_owner), so the robot
  // never gets an older correction than the RSI thread's last one. No handler call off the RSI
  // thread; a trajectory clocked by on_cycle() pauses for the standby's cycles, as for a hold.
  const bool held = current != RsiState::faulted && (standby || robot_holds(telegram, new_session));
  if (current == RsiState::faulted) {
    command.stop = true;  // keep the last correction (no jump) and ask the robot to stop
  } else if (standby) {
    // the command last sent goes out as is
  } else if (held) {
    // The robot did not take the last correction: send it again, whatever the handler would.
    const Six cart = command.cart_correction, axis = command.axis_correction;
    if (handler) handler->on_hold(cycle, command);
    command.cart_correction = cart;
    command.axis_correction = axis;
    held_cycles.add();
  } else if (handler) {
    handler->on_cycle(cycle, command);
  } else if (!commands->pop(command)) {
    if (cycle_in_session > 0) command_underruns.add();
  }
  if (command.fault && current != RsiState::faulted) enter_fault(RsiFault::handler, command.fault);
  if (standby) standby_replies.add();

  SenFields fields;
  fields.cart_correction = command.cart_correction;
  fields.axis_correction = command.axis_correction;
  fields.stop = command.stop;
  fields.ipoc_text = telegram.ipoc_text.view();
  const std::size_t size = write_sen(reply_buffer, fields, settings.names, settings.format);
  if (size == 0 || sendto(fd, reply_buffer.data(), size, 0, reinterpret_cast<const sockaddr*>(&source),
                          sizeof(source)) != static_cast<ssize_t>(size)) {
    send_errors.add();
  } else {
    replies.add();
  }
  const std::int64_t latency_ns = monotonic_ns() - t_rx;
  latency.add(latency_ns);
  if (static_cast<double>(latency_ns) > settings.overrun_us * 1000.0) overruns.add();

  CycleLogEntry entry{telegram.ipoc, t_rx, latency_ns, telegram.delay, {}, wakeup_ns, held, standby};
  std::copy(command.cart_correction.begin(), command.cart_correction.end(), entry.cart_correction);
  cycle_log->push(entry);

  have_last = true;
  last_ipoc_local = telegram.ipoc;
  last_ipoc.store(telegram.ipoc, std::memory_order_relaxed);
  last_rx_ns = t_rx;
  answered_delay = telegram.has_delay ? telegram.delay : 0;
  ++cycle_in_session;
  return true;
}

// Whether the robot still applies an older correction than our last reply. Delay counts
// consecutive late replies on a KR C4 (capture: 0, 1, 2, 0). If our last reply missed its cycle,
// each telegram since counted one more, so Delay is above the Delay of the telegram we answered.
// If it made it, Delay restarted at 0 and counts only telegrams lost on their way to us since;
// when those outnumber the answered Delay we hold a cycle we need not have (the move is only
// delayed). Comparing with the answered Delay rather than with 0 also keeps a controller that
// counts lates in total (unverified, docs/rsi.md) from freezing the move at its first late.
// Without a Delay element there is nothing to go by: no hold.
bool RsiDriver::Impl::robot_holds(const RobTelegram& telegram, bool new_session) const {
  return settings.hold_while_late && !new_session && cycle_in_session > 0 && telegram.has_delay &&
         telegram.delay > answered_delay;
}

void RsiDriver::Impl::record_interval(std::int64_t interval, std::int64_t cycle_ns) {
  const auto tolerance = static_cast<std::int64_t>(settings.interval_tolerance_ms * 1e6);
  if (std::llabs(interval - cycle_ns) > tolerance) interval_warnings.add();
  if (interval_count.get() == 0 || interval < interval_min_ns.load(std::memory_order_relaxed)) {
    interval_min_ns.store(interval, std::memory_order_relaxed);
  }
  if (interval > interval_max_ns.load(std::memory_order_relaxed)) interval_max_ns.store(interval, std::memory_order_relaxed);
  interval_sum_ns.store(interval_sum_ns.load(std::memory_order_relaxed) + interval, std::memory_order_relaxed);
  interval_count.add();
}

void RsiDriver::Impl::check_link(std::int64_t now, std::int64_t link_lost_ns) {
  if (state.load(std::memory_order_relaxed) != RsiState::active || now - last_rx_ns <= link_lost_ns) return;
  // The controller does not report faults, its stream just stops. If its last telegrams said
  // our replies were late up to its Timeout, the stop was an RSITimeout.
  if (last_delay + 1 >= settings.rsi_timeout_cycles) {
    enter_fault(RsiFault::rsi_timeout, "the robot's Delay reached its Timeout and the stream stopped");
    return;
  }
  link_losses.add();
  state.store(RsiState::link_lost);
}

void RsiDriver::Impl::enter_fault(RsiFault f, const char* detail) {
  fault_detail.store(detail);
  fault_delay.store(last_delay);
  fault.store(f);
  state.store(RsiState::faulted);
}

// A syscall, so only every 256 answered cycles, after the reply has gone out.
void RsiDriver::Impl::count_page_faults() {
  if (replies.get() % 256 != 0) return;
  page_faults.value.store(static_cast<std::uint64_t>(std::max<std::int64_t>(0, thread_page_faults() - faults_at_start)),
                          std::memory_order_relaxed);
}

void RsiDriver::Impl::reset_statistics_now() {
  latency.reset();
  wakeup_latency.reset();
  interval_count.value.store(0);
  interval_min_ns.store(0);
  interval_max_ns.store(0);
  interval_sum_ns.store(0);
}

}  // namespace pelletcell::rsi
