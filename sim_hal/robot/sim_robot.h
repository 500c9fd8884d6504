#pragma once
// A simulated KUKA controller running an RSI session: it sends a Rob telegram every cycle on an
// absolute-deadline clock and judges our replies the way the controller does (docs/rsi.md).
// Used by tests, benches, the standalone pelletcell-sim-robot and, as a library, the simulated
// cell (which reads tcp_pose() to move the world). Facts marked unverified are configurable.
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/geometry/kuka.h"
#include "hal/kuka_rsi/rsi_controller_config.h"
#include "hal/kuka_rsi/rsi_telegram.h"

namespace pelletcell::sim {

struct SimRobotConfig {
  std::string sensor_address = "127.0.0.1";  // where the controller's ETHERNET object sends
  std::uint16_t sensor_port = 49152;
  int cycle_ms = 4;
  std::uint64_t first_ipoc = 3393226;
  int timeout_cycles = 100;               // ETHERNET Timeout
  bool timeout_counts_consecutive = true; // unverified: consecutive (true) or total lates
  bool absolute = true;                   // #ABSOLUTE (true) or #RELATIVE
  bool holdon = true;                     // HOLDON="1": keep the last correction through lates
  std::string sentype = "ImFree";
  bool empty_first_telegram = false;      // RSI <= 2.3 behaviour
  KukaFrame start_pose{500, 0, 500, 0, 0, 180};  // config/sim-cell.yaml robot.rsi_start
  double max_correction_mm = 800;   // per axis; beyond: clamped (the RSI context's limits)
  double max_correction_deg = 60;
  double max_step_mm = 2.0;         // per cycle change of the correction; beyond: trip
  double max_step_deg = 0.5;
  double tcp_max_speed_mm_s = 1000; // the TCP follows the corrected setpoint at most this fast
  double tcp_max_speed_deg_s = 180;
  std::size_t record_capacity = 100000;  // cycles kept in the record (preallocated)
  bool realtime = false;  // try SCHED_FIFO for the robot thread
  int realtime_priority = 70;
  int cpu = -1;           // pin the robot thread to this CPU; -1: no pinning
  // > 0: wake this long before each tick and spin to it, so that the simulated clock keeps
  // time like the real controller's even where waking a thread takes long (idle vCPUs).
  int spin_us = 0;
  // A telegram leaving later than this after it could have is the simulated controller's own
  // overrun (a real controller's clock is hard real time), counted apart; the sensor still gets a
  // full cycle from the actual send to answer it (ReplyJudge).
  int on_time_tolerance_us = 500;
  rsi::RsiTelegramNames names;
  // The KRL loop program of `pelletctl rsi-config`: before each session's RSI_ON the robot takes
  // this way back (at its speeds, sending nothing, the IPOC clock running on) to
  // return_path->rsi_start, which then is the start pose. Unset: start() puts the robot at
  // start_pose at once (the stand-alone robot and the link tests).
  std::optional<rsi::RsiReturnPath> return_path;
};

enum class SimStopReason : std::uint8_t {
  none, stopped_by_caller, rsi_timeout, correction_limit, stop_requested, sentype_mismatch, socket_error
};
const char* to_string(SimStopReason reason);

enum class SimFault : std::uint8_t {
  drop_telegram,   // the telegram of a cycle is not sent (lost on the way to the sensor)
  drop_reply,      // the sensor's reply of a cycle is ignored (lost on the way back)
  delay_telegram,  // the telegram is sent `delay_us` late within its cycle
  duplicate,       // the telegram is sent twice
  reorder,         // the previous cycle's telegram is sent again after this one
  garbage,         // a malformed datagram is sent before the telegram
  silence,         // nothing sent, replies not judged: the stream stops, the session goes on
};

struct SimRobotCounters {
  std::uint64_t cycles = 0;        // ticks of the current session
  std::uint64_t telegrams_sent = 0;
  std::uint64_t good_replies = 0;
  // Cycles without a matching reply whose kernel receipt came within a cycle of the telegram's
  // leaving (ReplyJudge): the sensor side's lates (driver or network). Delay, Timeout and HOLDON
  // act on these.
  std::uint64_t late_cycles = 0;
  std::uint64_t stale_replies = 0; // replies with another cycle's IPOC
  std::uint64_t bad_replies = 0;   // unparseable replies
  std::uint64_t repeated_replies = 0;  // a second reply to an IPOC already answered
  std::int64_t delay = 0;          // consecutive lates right now
  std::int64_t max_delay = 0;
  std::uint64_t clamped_cycles = 0;
  std::uint64_t sessions = 0;
  // The old rule, for comparison with the figures measured before the judgement above: cycles without
  // a matching reply received before the next nominal tick (a telegram that left late had less
  // than a cycle; after a stall of the controller's thread, none).
  std::uint64_t late_by_next_tick = 0;
  // The simulated controller's own overruns (a KR C4's clock does not have them): telegrams that
  // left more than on_time_tolerance_us after they could have (the tick, or the end of the wait
  // for the previous reply), and the ticks of its clock that passed meanwhile.
  std::uint64_t telegrams_sent_late = 0;
  std::uint64_t controller_late_ticks = 0;
  std::uint64_t tick_overruns = 0;       // of the telegrams sent late, those more than a cycle late
  // The sensor-side lates split by whether that telegram was one sent late (it still had a cycle).
  std::uint64_t late_robot_late = 0;
  std::uint64_t late_robot_on_time = 0;
  double max_send_lateness_us = 0;  // after the nominal tick, waits for replies included
  double max_own_lateness_us = 0;   // the controller's own share of it
  bool realtime_scheduling = false;      // SCHED_FIFO verified with pthread_getschedparam
  bool pinned = false;
  bool kernel_timestamps = false;
  SimStopReason stop_reason = SimStopReason::none;
  // At a correction_limit stop: the largest translation step, the turn, and the two corrections.
  double trip_step_mm = 0;
  double trip_turn_deg = 0;
  rsi::Six trip_from{};
  rsi::Six trip_to{};
  bool running = false;
  std::uint64_t return_cycles = 0;  // cycles the way back to the start pose took before RSI_ON
};

// One cycle as the controller saw it, for smoothness checks.
struct SimCycleRecord {
  std::uint64_t ipoc = 0;
  bool reply_in_time = false;
  std::int64_t delay = 0;
  rsi::Six correction{};  // the correction in force after this cycle (absolute offset)
  rsi::Six setpoint{};    // start pose + correction
  rsi::Six actual{};      // TCP
  std::int64_t send_lateness_ns = 0;  // the telegram left this long after its tick
  std::int64_t reply_ns = -1;         // its reply's kernel receipt - the telegram's send; -1: none
  std::int64_t own_lateness_ns = 0;   // of send_lateness_ns, the controller's own (not waiting for a reply)
  bool reply_before_next_tick = false;  // the old rule's verdict
  std::uint64_t controller_late_ticks = 0;  // ticks the controller's own stall before this telegram took
};

class SimRobot {
 public:
  explicit SimRobot(SimRobotConfig config);
  ~SimRobot();
  SimRobot(const SimRobot&) = delete;
  SimRobot& operator=(const SimRobot&) = delete;

  // Starts a new RSI session from the start pose (and the given first IPOC when non-zero), after
  // the way back to it when config.return_path is set (the first telegram then leaves when the
  // robot is there). A running session is stopped first. Throws DeviceError when the socket cannot be made.
  void start(std::uint64_t first_ipoc = 0);
  void stop();  // like an E-stop: the stream simply ends
  bool running() const;

  void set_start_pose(const KukaFrame& pose);  // for the next start() (and the way back's goal)
  KukaFrame tcp_pose() const;                  // the actual TCP pose, base frame
  SimRobotCounters counters() const;
  std::vector<SimCycleRecord> record() const;  // the current session, oldest first
  std::uint16_t robot_port() const;            // source port of the telegrams

  // Applies to the next `cycles` cycles. delay_us only for delay_telegram.
  void inject(SimFault fault, int cycles, int delay_us = 0);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace pelletcell::sim
