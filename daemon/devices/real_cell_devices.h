#pragma once
// cell::CellDevices over the real drivers: the robot over RSI (RsiMotion), the suction gripper
// over Modbus TCP (GripperLink), the laser scanner as a ProfileSource (BinScanner). The cup TCP
// is gripper.T_flange_tcp on the flange: T_base_tcp = T_base_flange * T_flange_tcp.
// Lifecycle: configure (binds the RSI socket, configures the drivers) -> activate (threads,
// connections) -> deactivate; status() is a snapshot for the daemon's status command.
#include <Eigen/Geometry>
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "core/cell/cell_devices.h"
#include "core/config/cell_config.h"
#include "daemon/devices/bin_scanner.h"
#include "daemon/devices/gripper_link.h"
#include "daemon/devices/rsi_motion.h"
#include "hal/gripper_io/gripper_io.h"
#include "hal/llt_scanner/profile_source.h"

namespace pelletcell::devices {

struct DevicesOptions {
  bool activate = true;   // make_cell_devices() activates too
  bool realtime = true;   // SCHED_FIFO + mlockall for the RSI thread (a warning when not permitted)
  // Extra timing offset for the scan assembly (ms), on top of scanner.time_offset_ms (which is
  // the cell's calibration; this is for trying another value without editing the cell file).
  double scan_time_offset_ms = 0;
  double goal_tolerance_mm = 0.1;
  double goal_tolerance_deg = 0.05;
  double robot_wait_s = 3.0;  // a move waits this long for an RSI session
  // Injection points (tests, replay). Empty: the drivers named by the config.
  std::function<std::unique_ptr<scanner::ProfileSource>(const scanner::ProfileSourceSettings&)> make_profile_source;
  std::function<std::unique_ptr<gripper::GripperIo>()> make_gripper_io;
  rsi::RsiCycleHandler* rsi_cycle_probe = nullptr;  // see RsiMotionSettings::cycle_probe
};

enum class DevicesState : std::uint8_t { unconfigured, inactive, active };
const char* to_string(DevicesState state);

struct DevicesStatus {
  DevicesState state = DevicesState::unconfigured;
  RsiMotionStatus rsi;                 // RSI state, fault, counters, latency; moves
  gripper::GripperStatus gripper;      // link state, inputs, outputs
  scanner::ScannerStatus scanner;      // state, profiles, lost
  std::uint64_t scans = 0;
  std::optional<KukaFrame> flange_pose;  // last RIst
  std::optional<KukaFrame> tcp_pose;     // cup
};

class RealCellDevices final : public cell::CellDevices {
 public:
  RealCellDevices();
  ~RealCellDevices() override;

  void configure(const CellConfig& config, const DevicesOptions& options);  // ConfigError, DeviceError
  void activate();
  void deactivate();
  DevicesStatus status() const;
  std::uint16_t rsi_port() const;  // the bound RSI port (robot.rsi_port 0: ephemeral)

  void move_linear(const Eigen::Isometry3d& T_base_tcp_goal, double speed_mm_s) override;
  Eigen::Isometry3d tcp_pose() override;  // from the last RIst; DeviceError before the first
  void stop_motion() noexcept override;
  cell::ScanData scan_bin(int pass) override;
  cell::GripperReading set_vacuum(bool on) override;
  cell::GripperReading blow_off() override;
  cell::GripperReading gripper() override;
  bool wait_vacuum_ok(double timeout_ms) override;
  std::int64_t now_ns() override;
  void sleep_ms(double ms) override;

  RsiMotion& motion();
  BinScanner& scanner();  // DeviceError before configure()

 private:
  void require_active(const char* what) const;

  CellConfig config_;
  Eigen::Isometry3d T_flange_tcp_ = Eigen::Isometry3d::Identity();
  std::atomic<DevicesState> state_{DevicesState::unconfigured};
  std::unique_ptr<RsiMotion> motion_;
  std::unique_ptr<GripperLink> gripper_;
  std::unique_ptr<scanner::ProfileSource> source_;
  std::unique_ptr<BinScanner> scanner_;
};

// configure()d (and activate()d unless options.activate is false) devices for the cell.
std::unique_ptr<RealCellDevices> make_cell_devices(const CellConfig& config, const DevicesOptions& options = {});

}  // namespace pelletcell::devices
