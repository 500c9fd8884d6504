#pragma once
// Shared set-up: the cell of config/sim-cell.yaml, an RsiMotion on an ephemeral port with the
// simulated robot sending to it, and polling helpers (generous deadlines; assertions are on the
// state reached, never on the time taken).
#include <catch2/catch.hpp>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <memory>
#include <thread>

#include "core/config/config_loader.h"
#include "core/geometry/kuka.h"
#include "daemon/devices/rsi_motion.h"
#include "hal/kuka_rsi/rsi_controller_config.h"
#include "sim_hal/robot/sim_robot.h"

namespace devices_test {

using namespace pelletcell;
using namespace pelletcell::devices;

inline CellConfig sim_cell() { return load_cell_config(PELLETCELL_SOURCE_DIR "/config/sim-cell.yaml"); }

// A loopback port nobody listens on, from the kernel (SOCK_DGRAM or SOCK_STREAM): a port a
// device must be given before its peer starts, or a dead link.
inline std::uint16_t free_port(int type) {
  const int fd = ::socket(AF_INET, type, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  REQUIRE(::bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof(address)) == 0);
  socklen_t length = sizeof(address);
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&address), &length);
  ::close(fd);
  return ntohs(address.sin_port);
}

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
  // link_lost_cycles stays the cell's (50 cycles, 200 ms). It was 10 (40 ms) here, shorter than
  // the ~100 ms for which this VM stops a vCPU under load (docs/BENCHMARKS.md, RSI link): a stop
  // of the simulated robot's vCPU mid-move was a link loss and the move failed ("RSI link lost:
  // no telegram for 10 cycles (40 ms)", stop_motion case, 2026-12-13 11:10, load ~20).
  s.cycle_probe = probe;
  return s;
}

// The KRL program of pelletctl rsi-config: every session starts at robot.rsi_start, after the
// way back (sim-cell's cup, safe height and speeds; the robot's own start pose and speed limits).
inline rsi::RsiReturnPath return_path_for(const RobotSpec& robot) {
  rsi::RsiReturnPath r;
  r.rsi_start = robot.rsi_start;
  r.fast_mm_s = 0.8 * robot.max_speed_mm_s;
  r.turn_deg_s = robot.max_angular_speed_deg_s;
  return r;
}

inline sim::SimRobotConfig sim_robot_config(const RobotSpec& robot, std::uint16_t sensor_port) {
  sim::SimRobotConfig c;
  c.sensor_port = sensor_port;
  c.cycle_ms = robot.cycle_ms;
  c.start_pose = robot.rsi_start;
  c.return_path = return_path_for(robot);
  c.realtime = true;
  return c;
}

// The robot side of the KRL loop (RSI_ON / RSI_MOVECORR / RSI_OFF) as the tests drive it.
struct RobotRig {
  explicit RobotRig(const RobotSpec& robot, rsi::RsiCycleHandler* probe = nullptr) : rsi_start(robot.rsi_start) {
    motion.configure(motion_settings(robot, probe));
    sim_robot = std::make_unique<sim::SimRobot>(sim_robot_config(robot, motion.bound_port()));
    motion.activate();
    sim_robot->start();
  }
  ~RobotRig() {
    motion.deactivate();
    sim_robot->stop();
  }
  // A new RSI session as the KRL loop makes one: silent for pause_ms, then the way back to
  // robot.rsi_start, then RSI_ON there, IPOC (a millisecond clock) further on. The silence must
  // outlast link_lost_cycles (200 ms): the driver tells a new session by the IPOC jump only once
  // the link is lost, so the pause alone is longer than that, whatever the way back takes.
  void restart_session(int pause_ms = 300) {
    const std::uint64_t last_ipoc = motion.status().driver.last_ipoc;
    sim_robot->stop();
    std::this_thread::sleep_for(std::chrono::milliseconds(pause_ms));
    sim_robot->set_start_pose(rsi_start);
    sim_robot->start(last_ipoc + 1000 + static_cast<std::uint64_t>(pause_ms));
  }
  // A controller program that switches RSI on where the robot stands (no way back), at once:
  // the IPOC starts over lower, which names a new session.
  void restart_session_where_it_stands() {
    sim_robot->stop();
    sim_robot->set_start_pose(sim_robot->tcp_pose());
    sim_robot->start(1000);
  }
  Eigen::Isometry3d robot_pose() const { return to_isometry(sim_robot->tcp_pose()); }

  KukaFrame rsi_start;
  RsiMotion motion;
  std::unique_ptr<sim::SimRobot> sim_robot;
};

inline Eigen::Isometry3d flange(double x, double y, double z, double a = 0, double b = 0, double c = 180) {
  return to_isometry(KukaFrame{x, y, z, a, b, c});
}

}  // namespace devices_test
