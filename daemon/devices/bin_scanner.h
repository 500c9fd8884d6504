#pragma once
// One scan of the bin: move the flange to the sweep's run-up start, start acquisition on the
// profile source, sweep at picking.scan_speed_mm_s, stop, take the profiles, and assemble them
// with the RSI pose history (flange poses stamped on receipt) and T_flange_sensor.
#include <cstdint>
#include <vector>

#include "core/cell/cell_devices.h"
#include "core/config/cell_config.h"
#include "core/motion/bin_sweep.h"
#include "core/scan/scan_assembly.h"
#include "daemon/devices/rsi_motion.h"
#include "hal/llt_scanner/profile_source.h"

namespace pelletcell::devices {

struct BinScanSettings {
  // Added to scanner.time_offset_ms (the cell's calibrated lag between the RSI pose stamps and
  // the profile stamps; docs/cell-devices.md has the figure measured on the simulated cell).
  std::int64_t time_offset_ns = 0;
  double approach_speed_mm_s = 0;  // to the run-up start; 0: robot.max_speed_mm_s
  double acquire_wait_ms = 1000;   // the source must be acquiring within this
  double tail_ms = 30;             // after the sweep: profiles still on their way
};

// What one sweep recorded, before assembly (kept so that a calibration can re-assemble it).
struct RawScan {
  BinSweep sweep;
  std::vector<Profile> profiles;
  std::vector<StampedPose> flange_poses;
  std::int64_t sweep_begin_ns = 0, sweep_end_ns = 0;  // host monotonic, around run()
};

class BinScanner {
 public:
  BinScanner(const CellConfig& config, const BinScanSettings& settings, RsiMotion& motion,
             scanner::ProfileSource& source);

  // Throws DeviceError (no profiles, scanner not acquiring, motion failures), LimitError,
  // MotionInterrupted; acquisition is stopped on every way out.
  RawScan record(int pass, bool reverse = false);
  cell::ScanData assemble(const RawScan& raw) const;  // with the sweep's view
  ScanView view_of(const BinSweep& sweep) const;      // where that sweep looks from
  cell::ScanData scan(int pass) { return assemble(record(pass)); }

  AssemblyOptions assembly_options() const { return options_; }
  std::uint64_t scans() const { return scans_; }

 private:
  CellConfig config_;
  BinScanSettings settings_;
  AssemblyOptions options_;
  RsiMotion& motion_;
  scanner::ProfileSource& source_;
  std::uint64_t scans_ = 0;
};

}  // namespace pelletcell::devices
