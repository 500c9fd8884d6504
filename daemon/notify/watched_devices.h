#pragma once
// The controller thread's liveness, seen from the watchdog: the controller spends its working
// life inside device calls, so this decorator notes when the current call began. A call that
// lasts far longer than any move or scan can (hang limit) means the controller is stuck, and
// the watchdog stops pinging. Waiting for a command is not a device call and never counts.
#include <atomic>
#include <cstdint>
#include <optional>

#include "core/cell/cell_devices.h"

namespace pelletcell::daemon {

class WatchedDevices final : public cell::CellDevices {
 public:
  explicit WatchedDevices(cell::CellDevices& inner) : inner_(inner) {}

  void move_linear(const Eigen::Isometry3d& T_base_tcp_goal, double speed_mm_s) override;
  Eigen::Isometry3d tcp_pose() override { return inner_.tcp_pose(); }
  void stop_motion() noexcept override { inner_.stop_motion(); }
  cell::ScanData scan_bin(int pass) override;
  cell::GripperReading set_vacuum(bool on) override;
  cell::GripperReading blow_off() override;
  cell::GripperReading gripper() override { return inner_.gripper(); }
  bool wait_vacuum_ok(double timeout_ms) override;
  std::int64_t now_ns() override { return inner_.now_ns(); }
  void sleep_ms(double ms) override;

  // Seconds the controller has been inside the current blocking device call; nullopt if none.
  std::optional<double> busy_for_s() const;

 private:
  struct Busy;
  cell::CellDevices& inner_;
  std::atomic<std::int64_t> busy_since_ns_{0};
};

}  // namespace pelletcell::daemon
