#pragma once
// What the cell controller needs from the cell's devices, in one interface: the robot (cup TCP
// poses in the base frame), the whole bin scan, the suction gripper and time. daemon/devices
// implements it with the real drivers; tests implement it over the simulated world with virtual
// time. The controller never reads a clock or sleeps on its own: it asks this interface.
#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "core/cloud/point_cloud.h"
#include "core/detection/detector.h"
#include "core/scan/scan_assembly.h"

namespace pelletcell::cell {

struct GripperReading {
  bool connected = false, vacuum_ok = false, part_present = false;
  double vacuum_mbar = 0;
  // Tube-mouth light barriers, one per tube when wired (empty: none). interrupted: the beam now;
  // passes: interruptions (rising edges) the I/O driver has seen since it started, so a short
  // pulse between two controller reads is not lost.
  std::vector<bool> mouth_interrupted;
  std::vector<std::uint64_t> mouth_passes;
};

struct ScanData {
  PointCloud cloud;  // base frame, mm
  ScanReport report;
  // Where each sweep merged into the cloud looked from (detection tells shadow from free floor
  // with them); empty: unknown.
  std::vector<ScanView> views;
};

class CellDevices {
 public:
  virtual ~CellDevices() = default;
  // Cup TCP poses in the base frame. Blocks until the robot stands at the goal (within
  // tolerance); throws DeviceError (link lost, RSI fault, gripper unreachable), LimitError
  // (refused target), MotionInterrupted (stop_motion() was called meanwhile).
  virtual void move_linear(const Eigen::Isometry3d& T_base_tcp_goal, double speed_mm_s) = 0;
  virtual Eigen::Isometry3d tcp_pose() = 0;
  virtual void stop_motion() noexcept = 0;            // any thread: decelerate within limits
  virtual ScanData scan_bin(int pass) = 0;            // pass 0: default sweep; >0 recovery variants
  virtual GripperReading set_vacuum(bool on) = 0;
  virtual GripperReading blow_off() = 0;
  virtual GripperReading gripper() = 0;               // latest reading, no device round trip
  virtual bool wait_vacuum_ok(double timeout_ms) = 0;
  virtual std::int64_t now_ns() = 0;                  // monotonic; fakes make time virtual
  virtual void sleep_ms(double ms) = 0;
};

}  // namespace pelletcell::cell
