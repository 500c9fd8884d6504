#pragma once
// Shared set-up: the cell of config/sim-cell.yaml, an RsiMotion on an ephemeral port with the
// simulated robot sending to it, and polling helpers (generous deadlines; assertions are on the
// state reached, never on the time taken).
#include <chrono>
#include <memory>
#include <thread>

#include "core/config/config_loader.h"
#include "core/geometry/kuka.h"
#include "daemon/devices/rsi_motion.h"
#include "sim_hal/robot/sim_robot.h"

namespace devices_test {

using namespace pelletcell;
using namespace pelletcell::devices;

inline CellConfig sim_cell() { return load_cell_config(PELLETCELL_SOURCE_DIR "/config/sim-cell.yaml"); }

template <typename Predicate>
bool wait_until(Predicate&& predicate, double timeout_s = 5.0) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < deadline) {
    if (predicate()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return predicate();
}

inline RsiMotionSettings motion_settings(const RobotSpec& robot, rsi::RsiCycleHandler* probe = nullptr) {
  RsiMotionSettings s;
  s.robot = robot;
  s.driver = rsi::settings_from(robot);
  s.driver.port = 0;
  s.driver.realtime = true;  // SCHED_FIFO where permitted: the machine is shared with builds
  s.driver.link_lost_cycles = 10;
  s.cycle_probe = probe;
  return s;
}

inline sim::SimRobotConfig sim_robot_config(const RobotSpec& robot, std::uint16_t sensor_port) {
  sim::SimRobotConfig c;
  c.sensor_port = sensor_port;
  c.cycle_ms = robot.cycle_ms;
  c.start_pose = robot.rsi_start;
  c.realtime = true;
  return c;
}

// The robot side of the KRL loop (RSI_ON / RSI_MOVECORR / RSI_OFF) as the tests drive it.
struct RobotRig {
  explicit RobotRig(const RobotSpec& robot, rsi::RsiCycleHandler* probe = nullptr) {
    motion.configure(motion_settings(robot, probe));
    sim_robot = std::make_unique<sim::SimRobot>(sim_robot_config(robot, motion.bound_port()));
    motion.activate();
    sim_robot->start();
  }
  ~RobotRig() {
    motion.deactivate();
    sim_robot->stop();
  }
  // A new RSI session from where the robot stands, as the KRL loop makes one: silent for
  // pause_ms, then IPOC (a millisecond clock) further on by the pause and more.
  void restart_session(int pause_ms = 150) {
    const std::uint64_t last_ipoc = motion.status().driver.last_ipoc;
    sim_robot->stop();
    std::this_thread::sleep_for(std::chrono::milliseconds(pause_ms));
    sim_robot->set_start_pose(sim_robot->tcp_pose());
    sim_robot->start(last_ipoc + 1000 + static_cast<std::uint64_t>(pause_ms));
  }
  // A restart faster than link loss: the IPOC starts over lower, which names a new session.
  void restart_session_at_once() {
    sim_robot->stop();
    sim_robot->set_start_pose(sim_robot->tcp_pose());
    sim_robot->start(1000);
  }
  Eigen::Isometry3d robot_pose() const { return to_isometry(sim_robot->tcp_pose()); }

  RsiMotion motion;
  std::unique_ptr<sim::SimRobot> sim_robot;
};

inline Eigen::Isometry3d flange(double x, double y, double z, double a = 0, double b = 0, double c = 180) {
  return to_isometry(KukaFrame{x, y, z, a, b, c});
}

}  // namespace devices_test
