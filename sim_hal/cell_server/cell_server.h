#pragma once
// The simulated cell as one object: CellWorld stepped every 2 ms with the SimRobot's flange pose
// and the Modbus coils, the SimRobot as a KRL loop program (a new RSI session after each one
// ends), the Modbus gripper server fed from the world, the scanner profile stream fed by a
// capture thread at the sensor's rate, fault injection and the truth file. pelletcell-sim is a
// thin command line around it; tests run it in-process on ephemeral ports (docs/sim-cell.md).
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/config/cell_config.h"
#include "sim_hal/cell/cell_world.h"
#include "sim_hal/cell_server/fault_script.h"
#include "sim_hal/cell_server/profile_publisher.h"
#include "sim_hal/robot/sim_robot.h"
#include "sim_hal/world/scene.h"

namespace pelletcell::sim {

struct SimCellSettings {
  CellConfig config;
  Scene pile;
  std::uint64_t seed = 1;                 // world (nudges, falls) and scanner noise
  std::string modbus_address = "127.0.0.1";
  std::uint16_t modbus_port = 1502;       // 0: ephemeral
  std::string scanner_address = "127.0.0.1";
  std::uint16_t scanner_port = 32001;     // 0: ephemeral
  bool camera_enabled = false;            // serve the camera stream (sim_hal/camera, docs/camera.md)
  std::string camera_address = "127.0.0.1";
  std::uint16_t camera_port = 32002;      // 0: ephemeral
  std::string rsi_address = "127.0.0.1";  // where the robot sends (the daemon's RsiDriver)
  std::uint16_t rsi_port = 49152;
  std::vector<FaultSpec> faults;
  std::string truth_path;                 // empty: no truth file
  double rsi_restart_ms = 500;            // loop program: RSI_OFF -> next RSI_ON
  double world_step_ms = 2;
  double truth_interval_ms = 500;
  bool realtime_robot = false;            // SCHED_FIFO for the robot thread if permitted
  // The scanner's sink; default: make_stream_publisher(scanner_address, scanner_port).
  std::function<std::unique_ptr<ProfilePublisher>(const std::string&, std::uint16_t)> make_publisher;
};

// Addresses and ports from the cell file (gripper.*, scanner.*, robot.*, camera.* when enabled).
SimCellSettings settings_from(const CellConfig& config, Scene pile, std::uint64_t seed);

struct SimCellStats {
  std::uint64_t world_steps = 0;
  std::uint64_t step_overruns = 0;      // the world thread woke after its next deadline
  std::uint64_t rejected_steps = 0;     // CellWorld refused the pose
  std::uint64_t profiles_captured = 0;
  std::uint64_t profiles_missed = 0;    // capture slots that passed while the thread was late
  std::uint64_t profiles_gapped = 0;    // scanner_gap faults
  std::uint64_t profiles_published = 0; // as the publisher counts them
  std::uint64_t profiles_dropped = 0;   // a slow client
  double capture_cpu_us_mean = 0;       // thread CPU per captured profile
  std::uint64_t rsi_sessions = 0;       // started by us
  std::size_t faults_applied = 0;
  std::uint64_t truth_writes = 0;
};

class SimCellServer {
 public:
  // Builds the world, robot, servers (not started). Throws ConfigError for a cell or pile the
  // world refuses.
  explicit SimCellServer(SimCellSettings settings);
  ~SimCellServer();  // stop()
  SimCellServer(const SimCellServer&) = delete;
  SimCellServer& operator=(const SimCellServer&) = delete;

  // Binds every server and starts the threads and the first RSI session. Throws DeviceError
  // when a port cannot be bound.
  void start();
  // Stops every thread and server, writes the truth file one last time. Idempotent.
  void stop();

  std::uint16_t modbus_port() const;
  std::uint16_t scanner_port() const;
  std::uint16_t camera_port() const;  // 0 when the camera is not served
  // "READY rsi=ADDR:PORT modbus=ADDR:PORT scanner=ADDR:PORT" [+ " camera=ADDR:PORT" when served]
  std::string ready_line() const;

  std::string truth_json() const;
  std::string snapshot_json() const;
  // Reads the world under its lock (tests: where is the held pellet, what is in a tube).
  void inspect(const std::function<void(const CellWorld&)>& reader) const;
  SimCellStats stats() const;
  SimRobotCounters robot_counters() const;
  KukaFrame flange_pose() const;  // SimRobot::tcp_pose(): RSI runs in tool 0

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace pelletcell::sim
