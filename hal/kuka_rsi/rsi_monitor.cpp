// The driver's second, non-real-time thread: everything that may block or allocate (logging,
// the fault dump), at most one warning line per second.
#include <pthread.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cstring>

#include "hal/kuka_rsi/rsi_driver_impl.h"

namespace pelletcell::rsi {

void RsiDriver::Impl::monitor_loop() {
  using namespace std::chrono;
  pthread_setname_np(pthread_self(), "rsi-monitor");
  bool warned_realtime = false;
  RsiState last_state = state.load();
  auto last_warning = steady_clock::now() - seconds(2);
  std::uint64_t seen_intervals = 0, seen_overruns = 0, seen_late = 0, seen_garbage = 0;
  // Both threads are set up (activate() waits for them): where they run, once, for the log of a run.
  const auto where = [](int cpu, bool took) {
    if (cpu < 0) return std::string("unpinned");
    return took ? "on CPU " + std::to_string(cpu) : "unpinned (CPU " + std::to_string(cpu) + " refused)";
  };
  const std::string standby =
      standby_ready.load() ? "standby thread " + where(settings.standby_cpu, standby_affinity_errno.load() == 0)
                           : std::string("no standby");
  spdlog::info("rsi: RSI thread {}, {}", where(settings.cpu, affinity_errno.load() == 0), standby);
  while (running.load()) {
    std::this_thread::sleep_for(milliseconds(50));
    if (!warned_realtime &&
        (realtime_errno.load() || mlock_errno.load() || affinity_errno.load() || standby_affinity_errno.load())) {
      warned_realtime = true;
      if (realtime_errno.load()) {
        spdlog::warn("rsi: SCHED_FIFO priority {} not granted ({}); running with normal scheduling",
                     settings.realtime_priority, std::strerror(realtime_errno.load()));
      }
      if (mlock_errno.load()) spdlog::warn("rsi: mlockall failed ({}); pages may fault", std::strerror(mlock_errno.load()));
      if (affinity_errno.load()) {
        spdlog::warn("rsi: cannot pin the RSI thread to CPU {} ({}); it runs unpinned", settings.cpu,
                     std::strerror(affinity_errno.load()));
      }
      if (standby_affinity_errno.load()) {
        spdlog::warn("rsi: cannot pin the standby thread to CPU {} ({}); it runs unpinned", settings.standby_cpu,
                     std::strerror(standby_affinity_errno.load()));
      }
    }
    const RsiState now_state = state.load();
    if (now_state != last_state) {
      spdlog::info("rsi: {} -> {}", to_string(last_state), to_string(now_state));
      if (now_state == RsiState::faulted) dump_fault();
      last_state = now_state;
    }
    if (steady_clock::now() - last_warning >= seconds(1)) {
      const auto intervals = interval_warnings.get(), over = overruns.get(), late = late_replies.get(),
                 bad = garbage.get();
      if (intervals != seen_intervals || over != seen_overruns || late != seen_late || bad != seen_garbage) {
        spdlog::warn("rsi: {} intervals outside {} +- {} ms, {} overruns, {} late replies, {} garbage telegrams",
                     intervals - seen_intervals, settings.cycle_ms, settings.interval_tolerance_ms,
                     over - seen_overruns, late - seen_late, bad - seen_garbage);
        seen_intervals = intervals;
        seen_overruns = over;
        seen_late = late;
        seen_garbage = bad;
        last_warning = steady_clock::now();
      }
    }
  }
  // The totals of this activation, for comparing runs from their logs.
  spdlog::info("rsi: stopped after {} replies: {} late replies, {} answered by the standby, max Delay {}, {} link losses",
               replies.get(), late_replies.get(), standby_replies.get(), max_delay.load(), link_losses.get());
}

std::string RsiDriver::Impl::fault_message() const {
  const RsiFault f = fault.load();
  if (f == RsiFault::none) return {};
  std::string message = to_string(f);
  if (const char* detail = fault_detail.load()) message += std::string(": ") + detail;
  if (f == RsiFault::rsi_timeout) {
    message += " (last Delay " + std::to_string(fault_delay.load()) + ", Timeout " +
               std::to_string(settings.rsi_timeout_cycles) + "); restart the RSI session";
  }
  return message;
}

std::vector<CycleLogEntry> RsiDriver::Impl::recent(std::size_t max_entries) const {
  std::vector<CycleLogEntry> out;
  const std::uint64_t n = cycle_log->written();
  const std::uint64_t count = std::min<std::uint64_t>({n, max_entries, cycle_log->capacity()});
  out.reserve(count);
  CycleLogEntry e{};
  for (std::uint64_t index = n - count; index < n; ++index) {
    if (cycle_log->read(index, e)) out.push_back(e);
  }
  return out;
}

void RsiDriver::Impl::dump_fault() const {
  spdlog::error("rsi: fault: {}", fault_message());
  const auto entries = recent(32);
  for (const auto& e : entries) {
    spdlog::error("rsi:   IPOC {} latency {:.0f} us Delay {}{} RKorr {:.4f} {:.4f} {:.4f} {:.4f} {:.4f} {:.4f}", e.ipoc,
                  static_cast<double>(e.latency_ns) / 1e3, e.delay, e.held ? " (held)" : "", e.cart_correction[0],
                  e.cart_correction[1], e.cart_correction[2], e.cart_correction[3], e.cart_correction[4],
                  e.cart_correction[5]);
  }
}

}  // namespace pelletcell::rsi
