#pragma once
// Internal to sim_cell_server: the state SimCellServer's threads share and the clock they run on.
// Built, started and stopped in cell_server.cpp; the threads that read the world (stepping,
// scanner capture, camera frames) in world_threads.cpp; the supervisor (RSI sessions, Modbus
// outages, the truth file) in supervisor.cpp.
#include <time.h>

#include <Eigen/Geometry>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <thread>

#include "sim_hal/camera/camera_renderer.h"
#include "sim_hal/camera/camera_stream_server.h"
#include "sim_hal/cell_server/cell_server.h"
#include "sim_hal/cell_server/cell_stepper.h"
#include "sim_hal/modbus/modbus_server.h"
#include "sim_hal/scanner/laser_scanner_model.h"

namespace pelletcell::sim {
namespace server_detail {

inline std::int64_t monotonic_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

inline std::int64_t thread_cpu_ns() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

inline void sleep_until_ns(std::int64_t t_ns) {
  timespec ts{static_cast<time_t>(t_ns / 1'000'000'000), static_cast<long>(t_ns % 1'000'000'000)};
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

inline std::int64_t ms_to_ns(double ms) { return static_cast<std::int64_t>(std::llround(ms * 1e6)); }

SimRobotConfig robot_config(const SimCellSettings& s);
ModbusServerSettings modbus_settings(const SimCellSettings& s);

}  // namespace server_detail

struct SimCellServer::Impl {
  explicit Impl(SimCellSettings s);  // cell_server.cpp

  SimCellSettings settings;
  mutable std::mutex world_mutex;  // guards stepper (and through it the world)
  CellStepper stepper;
  SimRobot robot;
  ModbusGripperServer modbus;
  LaserScannerModel scanner;  // capture thread only (after start)
  Eigen::Isometry3d T_flange_sensor;
  std::unique_ptr<ProfilePublisher> publisher;
  std::unique_ptr<CameraRenderer> camera_renderer;  // both null: the camera is not served
  std::unique_ptr<CameraStreamServer> camera;

  std::atomic<bool> running{false};
  std::mutex wake_mutex;
  std::condition_variable wake;  // ends the supervisor's waits at stop()
  std::thread world_thread, capture_thread, supervisor_thread;
  std::int64_t t0_ns = 0;

  std::atomic<std::uint64_t> world_steps{0}, step_overruns{0}, profiles_captured{0}, profiles_missed{0},
      profiles_gapped{0}, rsi_sessions{0}, truth_writes{0}, capture_cpu_ns{0};
  std::atomic<std::uint32_t> pending_gap{0};
  std::mutex fault_mutex;
  double pending_modbus_down_ms = 0;  // guarded by fault_mutex

  void world_loop();
  void capture_loop();
  void supervisor_loop();
  void apply_device_fault(const FaultSpec& fault);
  void write_truth();
  // The world as the capture thread sees it (same lock, same copy) plus the tool where the robot is.
  camera::CameraFrame render_camera();
  std::uint64_t next_first_ipoc(std::uint64_t last_first_ipoc, std::int64_t session_started_ns,
                                std::int64_t session_ended_ns) const;
};

}  // namespace pelletcell::sim
