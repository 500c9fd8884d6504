#pragma once
// The suction gripper as the cell controller sees it: commands through the Modbus GripperIo
// driver (its own thread) executed with the map's timeout, readings from its status snapshot.
// A link that drops (coupler restarted, cable, switch) is ridden out: the driver reconnects with
// backoff and the coupler keeps its outputs meanwhile (config/sim-cell.yaml programs no coupler
// watchdog), so a command is retried and a vacuum wait is extended while the link is
// reconnecting, up to `ride_out_ms`; a link still down after that, or a device that refuses the
// map (faulted), is a DeviceError. A reading is `connected` only with inputs polled on the
// current connection: "no part" from a link that is down or just back is not a fact.
#include <cstdint>
#include <memory>

#include "core/cell/cell_devices.h"
#include "hal/gripper_io/gripper_io.h"

namespace pelletcell::devices {

cell::GripperReading reading_of(const gripper::GripperStatus& status);

class GripperLink {
 public:
  static constexpr double kDefaultRideOutMs = 5000;  // covers a few seconds of outage at 1 s max backoff

  // io == nullptr: gripper::make_modbus_gripper_io().
  explicit GripperLink(std::unique_ptr<gripper::GripperIo> io = nullptr, double ride_out_ms = kDefaultRideOutMs);
  void configure(const gripper::GripperIoSettings& settings);  // ConfigError
  void activate();
  void deactivate();

  // Throw DeviceError with the driver's cause when the command fails (still failing after the
  // ride-out while the link reconnects) or times out.
  cell::GripperReading set_vacuum(bool on);
  cell::GripperReading blow_off();
  cell::GripperReading reading() const;  // the latest snapshot, no device round trip
  // Polls the snapshot until vacuum_ok (fresh inputs on a live connection) or the timeout; time
  // with the link down does not count against the timeout (at most ride_out_ms of it).
  bool wait_vacuum_ok(double timeout_ms, double poll_ms = 5.0) const;
  gripper::GripperStatus status() const;

 private:
  cell::GripperReading execute(gripper::GripperCommand command);

  std::unique_ptr<gripper::GripperIo> io_;
  gripper::GripperIoSettings settings_;
  double ride_out_ms_;
};

}  // namespace pelletcell::devices
