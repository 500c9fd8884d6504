#pragma once
// Private to hal_kuka_rsi: the driver's state, shared by the three files that work on it along
// the thread boundary: rsi_driver.cpp (lifecycle and observation, any thread), rsi_thread.cpp
// (the real-time cycle) and rsi_monitor.cpp (the non-real-time logging thread).
#include <netinet/in.h>

#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "hal/kuka_rsi/rsi_driver.h"
#include "hal/kuka_rsi/spsc_queue.h"

namespace pelletcell::rsi {

std::int64_t monotonic_ns();

// Relaxed single-writer counter: the RSI thread increments, others read.
struct Counter {
  std::atomic<std::uint64_t> value{0};
  void add(std::uint64_t n = 1) { value.store(value.load(std::memory_order_relaxed) + n, std::memory_order_relaxed); }
  std::uint64_t get() const { return value.load(std::memory_order_relaxed); }
};

struct RsiDriver::Impl {
  RsiDriverSettings settings;
  int fd = -1;
  std::uint16_t port = 0;
  bool kernel_timestamps = false;  // SO_TIMESTAMPNS took: receipt stamped by the kernel
  RsiCycleHandler* handler = nullptr;

  std::unique_ptr<char[]> receive_buffer;
  std::array<RobTelegram, 2> telegrams{};
  std::array<sockaddr_in, 2> sources{};
  std::array<std::int64_t, 2> receive_times{};
  std::array<std::int64_t, 2> receive_wakeups{};
  std::array<char, 4096> reply_buffer{};
  std::unique_ptr<PoseHistory> poses;
  std::unique_ptr<SeqlockRing<CycleLogEntry>> cycle_log;
  std::unique_ptr<SpscQueue<RsiCommand>> commands;
  LatencyHistogram latency;         // kernel receipt -> sendto returned
  LatencyHistogram wakeup_latency;  // kernel receipt -> the datagram in our hands

  std::thread rsi_thread, monitor_thread, standby_thread;
  std::atomic<bool> running{false};
  std::atomic<bool> thread_ready{false};
  std::atomic<RsiState> state{RsiState::unconfigured};
  std::atomic<RsiFault> fault{RsiFault::none};
  std::atomic<const char*> fault_detail{nullptr};
  std::atomic<std::int64_t> fault_delay{0};
  std::atomic<bool> acknowledge_requested{false};
  std::atomic<bool> reset_requested{false};
  std::atomic<bool> realtime_ok{false}, memory_locked{false};
  std::atomic<int> realtime_errno{0}, mlock_errno{0}, affinity_errno{0}, standby_affinity_errno{0};

  // Written by the RSI thread only.
  Counter datagrams, replies, stale_skipped, duplicates, reordered, garbage, without_ipoc,
      ipoc_gaps, late_replies, held_cycles, sessions, link_losses, interval_warnings, overruns, send_errors,
      command_underruns, page_faults, spin_hits, spin_misses, standby_replies, standby_refused;
  std::atomic<std::int64_t> max_delay{0};
  std::atomic<std::uint64_t> last_ipoc{0};
  std::atomic<std::uint64_t> current_session{0};
  std::atomic<std::int64_t> interval_min_ns{0}, interval_max_ns{0}, interval_sum_ns{0};
  Counter interval_count;
  std::array<std::atomic<double>, 6> last_pose{};

  // Who reads the socket and answers: the RSI thread, or the standby thread while the RSI thread
  // is not running (rsi_standby.cpp). A try-lock between these two real-time threads, never
  // waited on: everything below, the telegram slots and buffers above, the counters, the pose
  // history and the cycle log are only touched by its holder, so each keeps a single writer at
  // a time and the release/acquire of this atomic orders them.
  enum Owner : int { kFree = 0, kRsiThread = 1, kStandby = 2 };
  std::atomic<int> socket_owner{kFree};
  bool acquire_socket(Owner who) {
    int expected = kFree;
    return socket_owner.compare_exchange_strong(expected, who, std::memory_order_acquire);
  }
  void release_socket() { socket_owner.store(kFree, std::memory_order_release); }
  std::atomic<bool> standby_ready{false}, standby_realtime_ok{false};
  std::atomic<int> test_stall_ms{0};
  std::atomic<std::uint64_t> test_stalls_begun{0}, test_stalls_ended{0};

  // Held by the socket's owner (above).
  bool have_last = false;
  std::uint64_t last_ipoc_local = 0;
  std::int64_t last_rx_ns = 0;
  std::int64_t last_delay = 0;
  std::int64_t answered_delay = 0;  // Delay of the telegram answered last in this session
  std::uint64_t cycle_in_session = 0;
  std::int64_t faults_at_start = 0;  // the thread's page faults when set-up was done
  RsiCommand command{};
  std::uint64_t unanswered_since_reply = 0;  // RsiCycle::unanswered_before; RSI thread or standby, as pending_slot
  int pending_slot = -1;  // a telegram the standby read but left to the RSI thread (a new session)
  // RSI thread only: for the spin's due time, copied while it owned the socket.
  bool spin_have_last = false;
  std::int64_t spin_last_rx_ns = 0;

  // rsi_thread.cpp
  void rsi_loop();
  void setup_realtime();
  bool wait_for_telegram(std::int64_t link_lost_ns);
  bool drain_and_answer(bool standby);
  bool receive(int slot, std::size_t& size, std::int64_t& t_rx, std::int64_t& wakeup_ns);
  bool answer(const RobTelegram& telegram, std::int64_t t_rx, std::int64_t wakeup_ns, const sockaddr_in& source,
              bool standby);
  void record_superseded(const RobTelegram& telegram, std::int64_t t_rx);
  bool robot_holds(const RobTelegram& telegram, bool new_session) const;
  void record_interval(std::int64_t interval, std::int64_t cycle_ns);
  void check_link(std::int64_t now, std::int64_t link_lost_ns);
  void enter_fault(RsiFault f, const char* detail);
  void count_page_faults();
  void reset_statistics_now();

  // rsi_standby.cpp
  void standby_loop();
  std::int64_t peek_oldest_receipt();

  // rsi_monitor.cpp
  void monitor_loop();
  std::string fault_message() const;
  std::vector<CycleLogEntry> recent(std::size_t max_entries) const;
  void dump_fault() const;

  void close_socket();
};

}  // namespace pelletcell::rsi
