#include "daemon/notify/watched_devices.h"

#include <chrono>

namespace pelletcell::daemon {
namespace {

std::int64_t steady_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

}  // namespace

// Marks the span of one blocking call (the controller makes them one at a time).
struct WatchedDevices::Busy {
  std::atomic<std::int64_t>& since;
  explicit Busy(std::atomic<std::int64_t>& s) : since(s) { since = steady_ns(); }
  ~Busy() { since = 0; }
};

void WatchedDevices::move_linear(const Eigen::Isometry3d& T_base_tcp_goal, double speed_mm_s) {
  const Busy busy(busy_since_ns_);
  inner_.move_linear(T_base_tcp_goal, speed_mm_s);
}

cell::ScanData WatchedDevices::scan_bin(int pass) {
  const Busy busy(busy_since_ns_);
  return inner_.scan_bin(pass);
}

cell::GripperReading WatchedDevices::set_vacuum(bool on) {
  const Busy busy(busy_since_ns_);
  return inner_.set_vacuum(on);
}

cell::GripperReading WatchedDevices::blow_off() {
  const Busy busy(busy_since_ns_);
  return inner_.blow_off();
}

bool WatchedDevices::wait_vacuum_ok(double timeout_ms) {
  const Busy busy(busy_since_ns_);
  return inner_.wait_vacuum_ok(timeout_ms);
}

void WatchedDevices::sleep_ms(double ms) {
  const Busy busy(busy_since_ns_);
  inner_.sleep_ms(ms);
}

std::optional<double> WatchedDevices::busy_for_s() const {
  const std::int64_t since = busy_since_ns_.load();
  if (since == 0) return std::nullopt;
  return static_cast<double>(steady_ns() - since) * 1e-9;
}

}  // namespace pelletcell::daemon
