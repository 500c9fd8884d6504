#pragma once
// The daemon's side of the robot link for tests: the real RsiDriver with a handler that streams
// one CorrectionStreamer per RSI session (as hal/kuka_rsi/rsi_move.cpp does), and blocking cup
// moves. Waits are bounded by deadlines so a broken link fails the test instead of hanging it.
#include <Eigen/Geometry>
#include <array>
#include <atomic>
#include <chrono>
#include <memory>
#include <stdexcept>
#include <thread>

#include "core/config/cell_config.h"
#include "core/geometry/kuka.h"
#include "core/motion/limits.h"
#include "core/motion/streamer.h"
#include "core/motion/trajectory.h"
#include "hal/kuka_rsi/rsi_driver.h"

namespace pelletcell::sim::testing {

class SessionHandler : public rsi::RsiCycleHandler {
 public:
  void on_cycle(const rsi::RsiCycle& cycle, rsi::RsiCommand& command) noexcept override {
    if (cycle.cycle_in_session == 0) {
      for (std::size_t k = 0; k < 6; ++k) start_[k].store(cycle.telegram.actual_pose[k]);
      stop_.store(false);
      session_.store(cycle.session);
      command = rsi::RsiCommand{};  // corrections are relative to this session's start pose
    }
    if (stop_.load()) command.stop = true;
    CorrectionStreamer* streamer = streamer_.load();
    if (!streamer || cycle.session != streamer_session_.load()) return;
    const KukaFrame c = streamer->next_cycle();
    command.cart_correction = {c.x_mm, c.y_mm, c.z_mm, c.a_deg, c.b_deg, c.c_deg};
  }
  // The robot missed a reply: the driver resends the last correction, the streamer waits.
  void on_hold(const rsi::RsiCycle&, rsi::RsiCommand& command) noexcept override {
    if (stop_.load()) command.stop = true;
  }
  std::uint64_t session() const { return session_.load(); }
  KukaFrame start_pose() const {
    return {start_[0].load(), start_[1].load(), start_[2].load(), start_[3].load(), start_[4].load(), start_[5].load()};
  }
  void publish(CorrectionStreamer* streamer, std::uint64_t session) {
    streamer_session_.store(session);
    streamer_.store(streamer);
  }
  void request_stop() { stop_.store(true); }

 private:
  std::array<std::atomic<double>, 6> start_{};
  std::atomic<std::uint64_t> session_{0};
  std::atomic<CorrectionStreamer*> streamer_{nullptr};
  std::atomic<std::uint64_t> streamer_session_{0};
  std::atomic<bool> stop_{false};
};

class RsiArm {
 public:
  explicit RsiArm(const CellConfig& config)
      : robot_(config.robot), T_flange_tcp_(to_isometry(config.gripper.T_flange_tcp)) {
    rsi::RsiDriverSettings settings = rsi::settings_from(config.robot);
    settings.port = 0;
    // SCHED_FIFO where permitted, as the daemon runs it: the machine is shared with builds, and
    // after the 280 ms scripted silence only 120 ms are left before the robot's Timeout (100
    // cycles); an ordinary thread waiting for a CPU behind the builds could use them up.
    settings.realtime = true;
    driver_.configure(settings);
    driver_.activate(&handler_);
  }
  ~RsiArm() { driver_.deactivate(); }
  std::uint16_t port() const { return driver_.bound_port(); }
  const rsi::RsiDriver& driver() const { return driver_; }

  // Waits for RSI session number `session` (1 = the first) and takes it over.
  KukaFrame wait_for_session(std::uint64_t session, double timeout_s = 10) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (handler_.session() < session) {
      if (std::chrono::steady_clock::now() > end) throw std::runtime_error("no RSI session " + std::to_string(session));
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    handler_.publish(nullptr, 0);
    CartesianLimits limits = CartesianLimits::from(robot_);
    limits.cycle_s = robot_.cycle_ms / 1000.0;
    old_streamers_.push_back(std::move(streamer_));  // the RSI thread may still hold the old one
    streamer_ = std::make_unique<CorrectionStreamer>(limits, to_isometry(handler_.start_pose()), limits.cycle_s,
                                                     robot_.absolute_corrections);
    handler_.publish(streamer_.get(), handler_.session());
    return handler_.start_pose();
  }

  // Moves the cup (TCP) to the goal in a straight line and waits until the robot stands there.
  void move_cup(const Eigen::Isometry3d& T_base_tcp_goal, double speed_mm_s) {
    CartesianLimits limits = CartesianLimits::from(robot_);
    limits.cycle_s = robot_.cycle_ms / 1000.0;
    limits.max_speed_mm_s = speed_mm_s;
    const Eigen::Isometry3d T_base_goal = T_base_tcp_goal * T_flange_tcp_.inverse();
    const auto trajectory = CartesianTrajectory::linear(streamer_->rest_pose(), T_base_goal, limits);
    streamer_->start(trajectory);
    // Generous: every cycle the robot misses is held, so a loaded machine stretches the move.
    const double allowed_s = 3 * trajectory.duration_s() + 10;
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(allowed_s);
    while (true) {
      if (std::chrono::steady_clock::now() > end) {
        throw std::runtime_error("move did not finish within " + std::to_string(allowed_s) + " s (streamer " +
                                 (streamer_->done() ? "done" : "still moving") + ", " +
                                 std::to_string(translation_distance_mm(flange(), T_base_goal)) + " mm to go, " +
                                 std::to_string(driver_.status().counters.held_cycles) + " cycles held)");
      }
      if (driver_.state() == rsi::RsiState::faulted) throw std::runtime_error(driver_.status().fault_message);
      if (streamer_->done() && translation_distance_mm(flange(), T_base_goal) < 0.05) return;
      std::this_thread::sleep_for(std::chrono::milliseconds(4));
    }
  }

  Eigen::Isometry3d flange() const {
    const rsi::Six p = driver_.status().last_actual_pose;
    return to_isometry(KukaFrame{p[0], p[1], p[2], p[3], p[4], p[5]});
  }
  Eigen::Isometry3d cup() const { return flange() * T_flange_tcp_; }
  void end_session() { handler_.request_stop(); }

 private:
  RobotSpec robot_;
  Eigen::Isometry3d T_flange_tcp_;
  rsi::RsiDriver driver_;
  SessionHandler handler_;
  std::unique_ptr<CorrectionStreamer> streamer_;
  std::vector<std::unique_ptr<CorrectionStreamer>> old_streamers_;
};

}  // namespace pelletcell::sim::testing
