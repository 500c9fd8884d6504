#pragma once
// cell::CellDevices with no hardware and no simulator behind it, so that the real pelletcelld
// can be tested as a process (notify messages, operator socket, shutdown, watchdog) without the
// whole cell: moves take a few ms of real time, every scan sees an empty bin, the cup never
// seals. hang_in_scan makes scan_bin block until stop_motion(), to test that a hung controller
// stops the watchdog pings.
#include <atomic>
#include <condition_variable>
#include <mutex>

#include "core/cell/cell_devices.h"

namespace pelletcell::daemon {

struct FakeDevicesOptions {
  double move_ms = 5;        // real time per move
  bool hang_in_scan = false;
};

class FakeCellDevices final : public cell::CellDevices {
 public:
  explicit FakeCellDevices(const Eigen::Isometry3d& T_base_tcp_start, FakeDevicesOptions options = {});

  void move_linear(const Eigen::Isometry3d& T_base_tcp_goal, double speed_mm_s) override;
  Eigen::Isometry3d tcp_pose() override;
  void stop_motion() noexcept override;
  cell::ScanData scan_bin(int pass) override;
  cell::GripperReading set_vacuum(bool on) override;
  cell::GripperReading blow_off() override;
  cell::GripperReading gripper() override;
  bool wait_vacuum_ok(double timeout_ms) override;
  std::int64_t now_ns() override;
  void sleep_ms(double ms) override;

  int moves() const { return moves_.load(); }
  int scans() const { return scans_.load(); }

 private:
  // Waits up to ms, or until stop_motion(); true when stopped.
  bool wait_or_stopped(double ms);

  FakeDevicesOptions options_;
  std::mutex mutex_;
  std::condition_variable stop_signal_;
  bool stop_ = false;
  Eigen::Isometry3d T_base_tcp_;
  cell::GripperReading gripper_;
  std::atomic<int> moves_{0}, scans_{0};
};

}  // namespace pelletcell::daemon
