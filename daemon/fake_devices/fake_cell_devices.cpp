#include "daemon/fake_devices/fake_cell_devices.h"

#include <chrono>
#include <thread>

#include "core/common/error.h"

namespace pelletcell::daemon {

FakeCellDevices::FakeCellDevices(const Eigen::Isometry3d& T_base_tcp_start, FakeDevicesOptions options)
    : options_(options), T_base_tcp_(T_base_tcp_start) {
  gripper_.connected = true;
  gripper_.vacuum_mbar = 0;
}

bool FakeCellDevices::wait_or_stopped(double ms) {
  std::unique_lock lock(mutex_);
  const auto duration = std::chrono::duration<double, std::milli>(ms);
  return stop_signal_.wait_for(lock, duration, [this] { return stop_; });
}

void FakeCellDevices::move_linear(const Eigen::Isometry3d& T_base_tcp_goal, double speed_mm_s) {
  if (!(speed_mm_s > 0)) throw LimitError("fake devices: speed must be > 0");
  {
    const std::lock_guard lock(mutex_);
    stop_ = false;
  }
  if (wait_or_stopped(options_.move_ms)) throw MotionInterrupted("fake devices: stop_motion");
  const std::lock_guard lock(mutex_);
  T_base_tcp_ = T_base_tcp_goal;
  ++moves_;
}

Eigen::Isometry3d FakeCellDevices::tcp_pose() {
  const std::lock_guard lock(mutex_);
  return T_base_tcp_;
}

void FakeCellDevices::stop_motion() noexcept {
  {
    const std::lock_guard lock(mutex_);
    stop_ = true;
  }
  stop_signal_.notify_all();
}

cell::ScanData FakeCellDevices::scan_bin(int) {
  {
    const std::lock_guard lock(mutex_);
    stop_ = false;
  }
  if (options_.hang_in_scan) {
    std::unique_lock lock(mutex_);
    stop_signal_.wait(lock, [this] { return stop_; });
    throw MotionInterrupted("fake devices: stop_motion during the hung scan");
  }
  if (wait_or_stopped(options_.move_ms)) throw MotionInterrupted("fake devices: stop_motion");
  ++scans_;
  return {};  // an empty bin: no points at all
}

cell::GripperReading FakeCellDevices::set_vacuum(bool on) {
  const std::lock_guard lock(mutex_);
  gripper_.vacuum_mbar = on ? -50 : 0;  // suction on, but nothing to seal against
  gripper_.vacuum_ok = false;
  gripper_.part_present = false;
  return gripper_;
}

cell::GripperReading FakeCellDevices::blow_off() { return set_vacuum(false); }

cell::GripperReading FakeCellDevices::gripper() {
  const std::lock_guard lock(mutex_);
  return gripper_;
}

bool FakeCellDevices::wait_vacuum_ok(double timeout_ms) {
  wait_or_stopped(std::min(timeout_ms, options_.move_ms));
  return false;
}

std::int64_t FakeCellDevices::now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

void FakeCellDevices::sleep_ms(double ms) {
  std::this_thread::sleep_for(std::chrono::duration<double, std::milli>(ms));
}

}  // namespace pelletcell::daemon
