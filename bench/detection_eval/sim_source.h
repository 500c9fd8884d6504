#pragma once
// Scenes for the evaluator from the project's simulator: a Bullet physics pile (sim_hal/world),
// scanned by the laser scanner model (shadows, detector occlusion, grazing dropout, noise,
// quantisation, outliers) along the default sweep over the bin (sim_hal/sweep) and assembled into
// a base-frame cloud by the real scan assembly; the same pipeline as `pelletctl sim-scan`.
#include <cstdint>
#include <vector>

#include "core/cloud/point_cloud.h"
#include "core/config/cell_config.h"
#include "core/detection/detector.h"
#include "core/geometry/cylinder.h"

namespace pelletcell::eval {

struct SimScene {
  std::vector<Cylinder> pellets;         // truth, canonical axes
  PointCloud cloud;
  // Per pellet: share of its upward surface (top-down silhouette cells whose surface faces up
  // within the scanner's incidence limit) in which a noiseless traced ray of the scan lit this
  // very pellet and gave a valid point. Occlusion, laser shadows and detector shadows all count.
  std::vector<double> observed_fraction;
  double observed_cell_mm = 0;
  // Per pellet: a valid traced ray lit its upward surface within 1 mm of an end along the axis
  // (the top cap of a standing pellet counts). Without one, nothing in the data says where the
  // pellet is along its axis.
  std::vector<char> end_observed;
  std::vector<ScanView> views;  // one per sweep merged into the cloud
};

// config: the cell (bin, scanner, mount, robot limits); pellet: its size (overrides config).
// sweeps 2: a second sweep with the sensor turned 180 deg about its z axis (flange A + 180), which
// puts the detector on the other side: the wall and neighbour shadows of one sweep are lit in the
// other. The clouds are merged; observation is the union of both.
SimScene make_sim_scene(const CellConfig& config, const PelletSpec& pellet, int pellets, std::uint64_t seed,
                        double speed_mm_s, int sweeps = 1);

// The scene -> cloud part alone (for hand-made scenes): scan `pellets` with the cell's scanner.
SimScene scan_sim_pellets(const CellConfig& config, const std::vector<Cylinder>& pellets, std::uint64_t seed,
                          double speed_mm_s, int sweeps = 1);

}  // namespace pelletcell::eval
