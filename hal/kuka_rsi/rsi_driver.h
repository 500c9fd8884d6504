#pragma once
// The sensor-PC side of KUKA RSI: one real-time thread answers every robot telegram on the UDP
// socket with a correction, within the 4 ms interpolation cycle (docs/rsi.md has the protocol
// facts this relies on). Lifecycle as in ros2_control: configure -> activate -> deactivate ->
// cleanup; a fault latches until acknowledge_fault().
//
// Per cycle the RSI thread does no heap allocation, no logging and takes no lock: state and
// counters are atomics, poses go to a seqlock ring, commands arrive through a handler called on
// the RSI thread or through a lock-free SPSC queue. A second, non-real-time thread logs warnings
// (at most once per second each) and dumps the recent-cycle log when a fault happens.
#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/config/cell_config.h"
#include "hal/kuka_rsi/latency_histogram.h"
#include "hal/kuka_rsi/pose_history.h"
#include "hal/kuka_rsi/rsi_telegram.h"

namespace pelletcell::rsi {

struct RsiDriverSettings {
  std::string listen_address = "127.0.0.1";
  std::uint16_t port = 49152;  // 0: an ephemeral port (tests); see RsiDriver::bound_port()
  int cycle_ms = 4;
  int link_lost_cycles = 25;     // no telegram for this many cycles -> link lost
  int rsi_timeout_cycles = 100;  // the controller's ETHERNET Timeout, to name RSITimeout faults
  double interval_tolerance_ms = 0.5;  // warn when a telegram interval leaves cycle +- this
  double overrun_us = 1000;            // a reply later than this after receipt is an overrun
  int reorder_window_ms = 100;  // an older IPOC within this window is a stale datagram, not a restart
  RsiTelegramNames names;
  SenFormat format;
  bool realtime = true;  // SCHED_FIFO + mlockall; a warning (not an error) when not permitted
  int realtime_priority = 60;
  // Pin the RSI thread to this CPU; -1: no pinning. One the process may not run on (not on this
  // machine, offline, outside its cpuset) is a warning and the thread runs unpinned.
  int cpu = -1;
  // > 0: sleep until this long before the next telegram is due (last receipt + cycle), then
  // busy-poll the socket until it arrives or as long again after it was due. Trades up to
  // 2 * spin_us of CPU per cycle for the scheduler's wake-up path. 0: block in poll() only.
  int spin_us = 0;
  // #ABSOLUTE with HOLDON=1: while the robot's Delay says it did not take our last reply, resend
  // that reply's correction instead of asking the handler for the next one (see RsiCycleHandler).
  // settings_from() sets it from robot.absolute_corrections; #RELATIVE increments are not held.
  bool hold_while_late = true;
  // A standby thread (SCHED_FIFO like the RSI thread, pinned to standby_cpu) answers a telegram
  // that is still unread in the socket standby_after_us after its receipt - the RSI thread is not
  // running (this VM stops single vCPUs for ~100 ms) - with the last correction again (a hold,
  // Stop as last sent) instead of letting the robot count a late reply. It never starts a
  // session and never calls the handler. docs/rsi.md "Standby reply". settings_from():
  // robot.rsi_standby_reply, robot.rsi_standby_cpu, robot.rsi_standby_after_us.
  bool standby_reply = false;
  int standby_cpu = -1;         // -1: no pinning (pin it to another CPU than `cpu`); as `cpu`
  int standby_after_us = 2000;  // > 0 and below the cycle
  void (*on_standby_thread_start)() = nullptr;  // test probe, called once on the standby thread
  std::size_t pose_history_size = 8192;  // ~33 s at 4 ms
  std::size_t cycle_log_size = 512;
  std::size_t command_queue_size = 4096;
};

// From the cell config (robot.*, robot.telegram names, the threads' CPUs, spin and standby); the
// rest keeps the defaults above.
RsiDriverSettings settings_from(const RobotSpec& robot);
RsiTelegramNames telegram_names_from(const RsiTelegramSpec& spec);

enum class RsiState : std::uint8_t { unconfigured, inactive, waiting_for_robot, active, link_lost, faulted };
enum class RsiFault : std::uint8_t { none, rsi_timeout, handler, socket };
const char* to_string(RsiState state);
const char* to_string(RsiFault fault);

// What the robot gets back each cycle. With #ABSOLUTE the correction is the offset from the pose
// RSI started at; with #RELATIVE an increment for this cycle.
struct RsiCommand {
  Six cart_correction{};  // X Y Z mm, A B C deg, in the correction frame of the RSI context
  Six axis_correction{};
  bool stop = false;
  const char* fault = nullptr;  // set (to a string literal) by a handler to fault the driver
};

struct RsiCycle {
  const RobTelegram& telegram;
  std::int64_t t_rx_ns;           // host CLOCK_MONOTONIC at receipt (by the kernel when it can stamp)
  std::uint64_t session;          // 1 for the first RSI session seen
  std::uint64_t cycle_in_session; // 0 on the first telegram of a session
  // Valid telegrams read since the last reply and not answered (superseded by a newer one in the
  // socket after a stall or a late read, or garbled): each one the robot counted late, so this
  // much of the telegram's Delay is ours. Delay above it on a session's first telegram means
  // telegrams went unanswered before any reached us: the session ran before we heard it.
  std::uint64_t unanswered_before = 0;
};

// Called on the RSI thread for every answered telegram; must not allocate, block or throw.
// `command` holds the previous cycle's command (zero at the start of a session).
//
// The robot holds (hold_while_late): the telegram's Delay rose above the Delay of the telegram we
// answered last, so that reply missed its cycle (or we skipped telegrams in a stall) and the robot
// (#ABSOLUTE, HOLDON=1) still applies an older correction than the one we sent. Advancing now
// would make it see two or more cycles' steps at once. The driver then calls on_hold() instead of
// on_cycle() and resends the previous correction whatever on_hold() writes there; `stop` and
// `fault` set in on_hold() are sent. A trajectory (or stop ramp) clocked by on_cycle() calls
// therefore pauses for the cycles the robot did not take, and the robot never sees a double step.
class RsiCycleHandler {
 public:
  virtual ~RsiCycleHandler() = default;
  virtual void on_cycle(const RsiCycle& cycle, RsiCommand& command) noexcept = 0;
  virtual void on_hold(const RsiCycle& /*cycle*/, RsiCommand& /*command*/) noexcept {}
};

struct RsiCounters {
  std::uint64_t datagrams = 0;         // everything received
  std::uint64_t replies = 0;           // telegrams answered
  std::uint64_t stale_skipped = 0;     // valid telegrams superseded by a newer one in the socket
  std::uint64_t duplicates = 0;        // same IPOC again: not answered twice
  std::uint64_t reordered = 0;         // older IPOC arriving late: ignored
  std::uint64_t garbage = 0;           // not parseable
  std::uint64_t without_ipoc = 0;      // skipped start-up telegrams
  std::uint64_t ipoc_gaps = 0;         // cycles the robot sent that never reached us
  std::uint64_t late_replies = 0;      // telegrams whose Delay said our previous reply was late
  std::uint64_t held_cycles = 0;       // answered with the previous correction (hold_while_late)
  std::int64_t max_delay = 0;
  std::uint64_t sessions = 0;
  std::uint64_t link_losses = 0;
  std::uint64_t interval_warnings = 0; // intervals outside cycle +- tolerance
  std::uint64_t overruns = 0;
  std::uint64_t send_errors = 0;
  std::uint64_t command_underruns = 0; // queue mode: a cycle found the command queue empty
  std::uint64_t page_faults = 0;       // of the RSI thread since its set-up (minor + major)
  std::uint64_t spin_hits = 0;         // spin_us > 0: the telegram arrived while spinning
  std::uint64_t spin_misses = 0;       // spin window over without a telegram
  std::uint64_t standby_replies = 0;   // answered by the standby thread (a hold), of `replies`
  std::uint64_t standby_refused = 0;   // left to the RSI thread by the standby (a new session)
  double interval_min_ms = 0, interval_max_ms = 0, interval_mean_ms = 0;
};

struct RsiStatus {
  RsiState state = RsiState::unconfigured;
  RsiFault fault = RsiFault::none;
  std::string fault_message;  // the cause, in words
  RsiCounters counters;
  LatencySummary reply_latency;   // kernel receipt of the telegram -> our sendto() returned
  LatencySummary wakeup_latency;  // kernel receipt -> the datagram read by the RSI thread
  bool kernel_timestamps = false; // SO_TIMESTAMPNS: receipt times are the kernel's (else: read time)
  bool realtime_scheduling = false;  // SCHED_FIFO verified with pthread_getschedparam
  bool memory_locked = false;
  int cpu = -1;                   // settings.cpu, as asked
  bool pinned = false;            // settings.cpu >= 0 and the affinity took
  bool standby_running = false;   // settings.standby_reply and its thread is set up
  bool standby_realtime = false;  // the standby thread's SCHED_FIFO verified
  int standby_cpu = -1;           // settings.standby_cpu, as asked
  bool standby_pinned = false;    // standby running, settings.standby_cpu >= 0 and the affinity took
  Six last_actual_pose{};
  std::uint64_t last_ipoc = 0;
};

// One entry of the recent-cycle log kept for fault analysis.
struct CycleLogEntry {
  std::uint64_t ipoc;
  std::int64_t t_rx_ns;
  std::int64_t latency_ns;
  std::int64_t delay;
  double cart_correction[6];
  std::int64_t wakeup_ns = 0;  // kernel receipt -> read by the RSI thread
  bool held = false;           // the previous correction resent (hold_while_late, or standby)
  bool standby = false;        // answered by the standby thread
};

class RsiDriver {
 public:
  RsiDriver();
  ~RsiDriver();
  RsiDriver(const RsiDriver&) = delete;
  RsiDriver& operator=(const RsiDriver&) = delete;

  // Binds the socket and allocates every buffer. Throws ConfigError / DeviceError.
  void configure(const RsiDriverSettings& settings);
  // Starts the RSI thread. handler == nullptr: commands come from push_command().
  void activate(RsiCycleHandler* handler = nullptr);
  void deactivate();
  void cleanup();  // closes the socket
  void acknowledge_fault();  // faulted -> waiting for robot

  std::uint16_t bound_port() const;
  RsiStatus status() const;
  RsiState state() const;
  std::uint64_t session() const;
  const PoseHistory& pose_history() const;
  std::vector<CycleLogEntry> recent_cycles(std::size_t max_entries) const;
  void reset_statistics();  // latency histogram and interval statistics (while active is fine)

  // Queue mode (no handler): one command is consumed per answered cycle; when the queue is empty
  // the last command is held. Single producer. False when the queue is full.
  bool push_command(const RsiCommand& command);
  std::size_t queued_commands() const;

  // Test hook: the RSI thread sleeps this long once, at the top of its next loop iteration, as
  // if its CPU had been stopped (tests of the standby reply). It returns at once; how soon the
  // thread takes the stall depends on the scheduler, so test_stalls() counts the stalls begun
  // and ended for a test to wait on.
  void stall_rsi_thread_for_test(int ms);
  struct TestStalls {
    std::uint64_t begun = 0, ended = 0;
  };
  TestStalls test_stalls() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace pelletcell::rsi
