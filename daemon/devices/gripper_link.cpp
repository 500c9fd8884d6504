#include "daemon/devices/gripper_link.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>
#include <thread>

#include "core/common/error.h"

namespace pelletcell::devices {

namespace {

using Clock = std::chrono::steady_clock;

Clock::time_point after_ms(double ms) {
  return Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double, std::milli>(ms));
}

// The driver is on its way back to the device; a faulted link (the device refuses our map) or a
// deactivated one will not come back by waiting.
bool link_coming_back(gripper::GripperLinkState state) {
  return state == gripper::GripperLinkState::connecting || state == gripper::GripperLinkState::reconnecting;
}

constexpr auto kRetryPause = std::chrono::milliseconds(20);

}  // namespace

cell::GripperReading reading_of(const gripper::GripperStatus& status) {
  const bool fresh = status.connected && status.inputs_valid;
  cell::GripperReading reading;
  reading.connected = fresh;
  reading.vacuum_ok = fresh && status.vacuum_ok;
  reading.part_present = fresh && status.part_present;
  reading.vacuum_mbar = fresh ? status.vacuum_mbar : 0.0;
  if (fresh) {
    reading.mouth_interrupted = status.mouth_interrupted;
    reading.mouth_passes = status.mouth_passes;
  }
  return reading;
}

GripperLink::GripperLink(std::unique_ptr<gripper::GripperIo> io, double ride_out_ms)
    : io_(io ? std::move(io) : gripper::make_modbus_gripper_io()), ride_out_ms_(std::max(0.0, ride_out_ms)) {}

void GripperLink::configure(const gripper::GripperIoSettings& settings) {
  io_->configure(settings);
  settings_ = settings;
}
void GripperLink::activate() { io_->activate(); }
void GripperLink::deactivate() { io_->deactivate(); }

cell::GripperReading GripperLink::execute(gripper::GripperCommand command) {
  const auto timeout = std::chrono::milliseconds(static_cast<long>(std::ceil(settings_.map.timeout_ms)));
  const auto ride_out_end = after_ms(ride_out_ms_);
  // Every command is a coil write (blow_off a pulse): repeating one that may have reached the
  // device before the link dropped does no harm.
  for (int attempt = 1;; ++attempt) {
    const gripper::GripperResult result = io_->execute(command, timeout);
    if (result.ok) return reading_of(result.status);
    if (!link_coming_back(io_->status().state) || Clock::now() >= ride_out_end) {
      throw DeviceError(std::string("gripper ") + gripper::to_string(command) + " failed" +
                        (attempt > 1 ? " (" + std::to_string(attempt) + " attempts while the link reconnected)" : "") +
                        ": " + result.error);
    }
    std::this_thread::sleep_for(kRetryPause);
  }
}

cell::GripperReading GripperLink::set_vacuum(bool on) {
  return execute(on ? gripper::GripperCommand::vacuum_on : gripper::GripperCommand::vacuum_off);
}
cell::GripperReading GripperLink::blow_off() { return execute(gripper::GripperCommand::blow_off); }
cell::GripperReading GripperLink::reading() const { return reading_of(io_->status()); }
gripper::GripperStatus GripperLink::status() const { return io_->status(); }

bool GripperLink::wait_vacuum_ok(double timeout_ms, double poll_ms) const {
  const auto poll = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double, std::milli>(poll_ms));
  auto deadline = after_ms(std::max(0.0, timeout_ms));
  const auto latest = after_ms(std::max(0.0, timeout_ms) + ride_out_ms_);
  while (true) {
    const cell::GripperReading now = reading();
    if (now.vacuum_ok) return true;
    // While the link is down the cup cannot be judged: the wait is pushed back by the outage.
    if (!now.connected) deadline = std::min(latest, deadline + poll);
    if (Clock::now() >= deadline) return false;
    std::this_thread::sleep_for(poll);
  }
}

}  // namespace pelletcell::devices
