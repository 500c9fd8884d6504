#include "daemon/devices/gripper_link.h"

#include <chrono>
#include <cmath>
#include <thread>

#include "core/common/error.h"

namespace pelletcell::devices {

cell::GripperReading reading_of(const gripper::GripperStatus& status) {
  cell::GripperReading reading;
  reading.connected = status.connected;
  reading.vacuum_ok = status.connected && status.inputs_valid && status.vacuum_ok;
  reading.part_present = status.connected && status.inputs_valid && status.part_present;
  reading.vacuum_mbar = status.inputs_valid ? status.vacuum_mbar : 0.0;
  return reading;
}

GripperLink::GripperLink(std::unique_ptr<gripper::GripperIo> io)
    : io_(io ? std::move(io) : gripper::make_modbus_gripper_io()) {}

void GripperLink::configure(const gripper::GripperIoSettings& settings) {
  io_->configure(settings);
  settings_ = settings;
}
void GripperLink::activate() { io_->activate(); }
void GripperLink::deactivate() { io_->deactivate(); }

cell::GripperReading GripperLink::execute(gripper::GripperCommand command) {
  const auto timeout = std::chrono::milliseconds(static_cast<long>(std::ceil(settings_.map.timeout_ms)));
  const gripper::GripperResult result = io_->execute(command, timeout);
  if (!result.ok) {
    throw DeviceError(std::string("gripper ") + gripper::to_string(command) + " failed: " + result.error);
  }
  return reading_of(result.status);
}

cell::GripperReading GripperLink::set_vacuum(bool on) {
  return execute(on ? gripper::GripperCommand::vacuum_on : gripper::GripperCommand::vacuum_off);
}
cell::GripperReading GripperLink::blow_off() { return execute(gripper::GripperCommand::blow_off); }
cell::GripperReading GripperLink::reading() const { return reading_of(io_->status()); }
gripper::GripperStatus GripperLink::status() const { return io_->status(); }

bool GripperLink::wait_vacuum_ok(double timeout_ms, double poll_ms) const {
  const auto deadline = std::chrono::steady_clock::now() +
                        std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                            std::chrono::duration<double, std::milli>(std::max(0.0, timeout_ms)));
  while (true) {
    if (reading().vacuum_ok) return true;
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::duration<double, std::milli>(poll_ms));
  }
}

}  // namespace pelletcell::devices
