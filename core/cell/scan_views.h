#pragma once
// Which sweeps make a scan and what they can see. A scan may merge several sweep passes
// (picking.scan_passes; core/motion/bin_sweep.h: 0 straight down, 1 and 2 tilted about the laser
// line) into one cloud; recovery scans try the passes the normal scan does not use; and "the bin
// is empty" needs the scans that saw nothing to have covered the whole bin floor between them,
// because each view leaves a strip beside a wall in the laser's or the detector's shadow.
// Pure geometry and bookkeeping, no I/O.
#include <vector>

#include "core/cell/cell_devices.h"
#include "core/config/cell_config.h"
#include "core/geometry/cylinder.h"

namespace pelletcell::cell {

// Appends more's cloud and views to into; the report's counts are summed (the clock fit is into's).
void append_scan(ScanData& into, ScanData&& more);

// Every pass in order, merged. Throws what scan_bin throws.
ScanData scan_passes(CellDevices& devices, const std::vector<int>& passes);

// The next single-pass recovery view: the lowest pass of 0..2 neither in the normal scan nor
// already tried since the last batch; none left: an empty vector.
std::vector<int> next_recovery_passes(const std::vector<int>& scan_passes, const std::vector<int>& tried);

// Where a pellet could lie unseen by every one of these passes: sample points on a 2 mm grid over
// the bin, inset by the pellet radius from the walls, at half a pellet diameter above the floor
// (below any pellet's top), that no pass reaches with both the laser (inside its fan, from the
// sweep's line) and the detector past the bin walls. The bin is taken to hold no pellets (this is
// the empty-bin check), so only the walls cast shadows. Throws as plan_bin_sweep does.
struct FloorCoverage {
  int samples = 0;
  std::vector<Eigen::Vector3d> unseen;  // base frame, mm
  bool complete() const { return samples > 0 && unseen.empty(); }
};
FloorCoverage floor_coverage(const CellConfig& config, const std::vector<int>& passes);

// The same with pellets still in the bin (the detections of a batch about to be picked): they
// cast shadows too, and where one is, no other pellet's axis can be. So a sample closer than
// skip_mm to an occluder's surface (or inside it) is not a place to look; every other sample
// must be reached by some pass with rays clear of the walls and of every occluder (grown by
// 0.5 mm, the ray test steps 0.5 mm).
FloorCoverage floor_coverage(const CellConfig& config, const std::vector<int>& passes,
                             const std::vector<Cylinder>& occluders, double skip_mm);

}  // namespace pelletcell::cell
