#pragma once
// The robot as the daemon drives it: an RsiDriver in handler mode whose real-time handler feeds
// a CorrectionStreamer's correction into every reply, and blocking moves planned off the RSI
// thread. All poses here are FLANGE poses in the base frame (RSI runs in tool 0).
//
// Sessions: the KRL program of `pelletctl rsi-config` takes the robot back to robot.rsi_start
// before every RSI_ON (docs/daemon.md, "Where an RSI session starts"). The handler remembers the
// first RIst of each session; a non-real-time session thread checks it against robot.rsi_start
// (a session that starts elsewhere is refused: every move fails naming both poses) and builds a
// streamer for it in the spare one of two slots, published with one atomic store (session and
// slot packed). Until it is published, the handler answers with a zero correction (the robot
// holds still). A session that was already running when we first heard it (its first telegram
// reports late replies: a dead daemon's, or ours from before a long stall) is not ours to move
// in: we do not know the correction in force beyond what RSol says, so the handler holds that
// one (no step) and sends Stop until the controller ends it; the next one starts at
// robot.rsi_start. A move starts only on a session whose replies are in time, and a session that
// ends before a move was commanded in it is waited out, not a fault. The RSI thread never
// allocates, locks or logs.
#include <Eigen/Geometry>
#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "core/config/cell_config.h"
#include "core/geometry/interpolation.h"
#include "core/motion/limits.h"
#include "core/motion/trajectory.h"
#include "hal/kuka_rsi/rsi_driver.h"

namespace pelletcell::devices {

struct RsiMotionSettings {
  RobotSpec robot;                // limits, workspace, corrections mode
  rsi::RsiDriverSettings driver;  // usually rsi::settings_from(robot) (port 0: ephemeral)
  double goal_tolerance_mm = 0.1;   // RIst must be this close to the goal for a move to finish
  double goal_tolerance_deg = 0.05;
  double timeout_margin_s = 1.0;    // a move may take its planned duration * 1.2 + this
  double robot_wait_s = 3.0;        // a move waits this long for an RSI session to be ready
  double stop_wait_s = 3.0;         // after stop_motion(): wait this long for the robot to rest
  // A session that ended (or was ended) before any motion in it: wait this long for the next
  // (the controller's restart gap plus the KRL program's way back to robot.rsi_start).
  double next_session_wait_s = 30.0;
  // A session's first RIst must be this close to robot.rsi_start.
  double session_start_tolerance_mm = 1.0;
  double session_start_tolerance_deg = 0.1;
  // A move starts only after this many telegrams in a row reported no late reply (Delay 0).
  int in_time_cycles = 10;
  // Called on the RSI thread after the motion handler, every cycle (tests, monitoring): on_cycle,
  // or on_hold on a cycle the driver holds (the robot missed a reply; see rsi::RsiCycleHandler).
  // Must obey the RSI thread's rules. Not owned.
  rsi::RsiCycleHandler* cycle_probe = nullptr;
};

struct RsiMotionCounters {
  std::uint64_t moves = 0;          // moves that reached their goal
  std::uint64_t moves_refused = 0;  // LimitError before any motion
  std::uint64_t moves_failed = 0;   // DeviceError during the move
  std::uint64_t moves_interrupted = 0;
  std::uint64_t streamers_built = 0;  // one per RSI session seen
  std::uint64_t sessions_refused = 0;  // started away from robot.rsi_start
  std::uint64_t sessions_joined = 0;   // already running when first heard: held and ended (Stop)
  std::uint64_t sessions_waited_out = 0;  // ended before any motion in them: waited for the next
};

struct RsiMotionStatus {
  rsi::RsiStatus driver;
  std::uint64_t ready_session = 0;  // the session the published streamer belongs to (0: none)
  bool moving = false;
  RsiMotionCounters counters;
  // What the next move waits for or why sessions are refused ("" when a session is ready).
  std::string session_note;
};

class RsiMotion {
 public:
  RsiMotion();
  ~RsiMotion();
  RsiMotion(const RsiMotion&) = delete;
  RsiMotion& operator=(const RsiMotion&) = delete;

  // Binds the RSI socket (ConfigError / DeviceError). Only while inactive.
  void configure(const RsiMotionSettings& settings);
  void activate();    // starts the RSI thread and the session thread
  void deactivate();  // asks the robot to end the session (Stop = 1), then stops both threads
  bool active() const;
  std::uint16_t bound_port() const;

  // Straight line + slerp from where the robot rests to the goal, at most `speed_mm_s`
  // (capped at robot.max_speed_mm_s). Blocks until done and RIst is within tolerance.
  // Throws LimitError (refused goal or speed <= 0; nothing moved), DeviceError (no robot, link
  // lost, RSI fault, session restarted mid-move, a session started away from robot.rsi_start,
  // timeout), MotionInterrupted (stop_motion()).
  void move_linear(const Eigen::Isometry3d& T_base_flange_goal, double speed_mm_s);
  // Any trajectory that starts where the robot rests (e.g. a scanning sweep); same waiting and
  // errors. The goal is trajectory.goal_pose().
  void run(const CartesianTrajectory& trajectory);
  // The pose the next move starts from (the current streamer's rest pose). DeviceError if no
  // session is ready within robot_wait_s.
  Eigen::Isometry3d rest_pose();
  void stop_motion() noexcept;  // any thread

  std::optional<StampedPose> latest_flange_pose() const;  // last RIst, stamped on receipt
  const rsi::PoseHistory& pose_history() const;
  const CartesianLimits& limits() const;
  const RsiMotionSettings& settings() const;
  RsiMotionStatus status() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace pelletcell::devices
