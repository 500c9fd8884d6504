#pragma once
// The suction gripper as the cell controller sees it: commands through the Modbus GripperIo
// driver (its own thread) executed with the map's timeout, readings from its status snapshot.
#include <cstdint>
#include <memory>

#include "core/cell/cell_devices.h"
#include "hal/gripper_io/gripper_io.h"

namespace pelletcell::devices {

cell::GripperReading reading_of(const gripper::GripperStatus& status);

class GripperLink {
 public:
  // io == nullptr: gripper::make_modbus_gripper_io().
  explicit GripperLink(std::unique_ptr<gripper::GripperIo> io = nullptr);
  void configure(const gripper::GripperIoSettings& settings);  // ConfigError
  void activate();
  void deactivate();

  // Throw DeviceError with the driver's cause when the command fails or times out.
  cell::GripperReading set_vacuum(bool on);
  cell::GripperReading blow_off();
  cell::GripperReading reading() const;  // the latest snapshot, no device round trip
  // Polls the snapshot until vacuum_ok (fresh inputs on a live connection) or the timeout.
  bool wait_vacuum_ok(double timeout_ms, double poll_ms = 5.0) const;
  gripper::GripperStatus status() const;

 private:
  cell::GripperReading execute(gripper::GripperCommand command);

  std::unique_ptr<gripper::GripperIo> io_;
  gripper::GripperIoSettings settings_;
};

}  // namespace pelletcell::devices
