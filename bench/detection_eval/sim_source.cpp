#include "bench/detection_eval/sim_source.h"

#include <algorithm>
#include <cmath>

#include "core/geometry/cylinder_surface.h"
#include "core/geometry/kuka.h"
#include "core/scan/scan_assembly.h"
#include "sim_hal/scan/simulated_scan.h"
#include "sim_hal/world/pile.h"
#include "sim_hal/world/scene.h"

namespace pelletcell::eval {
namespace {

// Cells of the observation grid: every cell must be crossed by at least one profile, so the cell
// is larger than the profile spacing along the sweep (1.5 x, at least 0.25 mm).
struct ObservationGrid {
  double x0 = 0, y0 = 0, cell = 0.5;
  int nx = 0, ny = 0;
  std::vector<int> lit_pellet;  // -1: none; else the pellet a valid ray lit on its top surface
  int index(double x, double y) const {
    const int ix = static_cast<int>(std::floor((x - x0) / cell));
    const int iy = static_cast<int>(std::floor((y - y0) / cell));
    if (ix < 0 || iy < 0 || ix >= nx || iy >= ny) return -1;
    return iy * nx + ix;
  }
};

std::vector<double> observed_fractions(const std::vector<Cylinder>& pellets, const ObservationGrid& grid,
                                       double max_incidence_deg) {
  const double min_normal_z = std::cos(max_incidence_deg * 3.14159265358979 / 180);
  std::vector<double> out;
  for (std::size_t i = 0; i < pellets.size(); ++i) {
    const Eigen::Vector3d h = half_extents(pellets[i]);
    int expected = 0, observed = 0;
    for (int iy = 0; iy < grid.ny; ++iy) {
      const double y = grid.y0 + (iy + 0.5) * grid.cell;
      if (std::abs(y - pellets[i].center_mm.y()) > h.y()) continue;
      for (int ix = 0; ix < grid.nx; ++ix) {
        const double x = grid.x0 + (ix + 0.5) * grid.cell;
        if (std::abs(x - pellets[i].center_mm.x()) > h.x()) continue;
        const auto hit = top_hit(pellets[i], x, y);
        if (!hit || hit->normal.z() < min_normal_z) continue;
        ++expected;
        observed += grid.lit_pellet[static_cast<std::size_t>(iy * grid.nx + ix)] == static_cast<int>(i);
      }
    }
    out.push_back(expected ? double(observed) / expected : 0.0);
  }
  return out;
}

}  // namespace

SimScene scan_sim_pellets(const CellConfig& config, const std::vector<Cylinder>& pellets, std::uint64_t seed,
                          double speed_mm_s, int sweeps) {
  SimScene out;
  out.pellets = pellets;
  const ScanWorld world{pellets, config.bin};

  ObservationGrid grid;
  grid.cell = std::max(0.25, 1.5 * speed_mm_s / config.scanner.profile_rate_hz);
  grid.x0 = config.bin.x_min_mm, grid.y0 = config.bin.y_min_mm;
  grid.nx = static_cast<int>(std::ceil((config.bin.x_max_mm - grid.x0) / grid.cell));
  grid.ny = static_cast<int>(std::ceil((config.bin.y_max_mm - grid.y0) / grid.cell));
  grid.lit_pellet.assign(static_cast<std::size_t>(grid.nx * grid.ny), -1);
  out.observed_cell_mm = grid.cell;
  out.end_observed.assign(pellets.size(), 0);

  // The truth of what was observed: trace each profile's rays again, noiseless, right after it.
  const auto observe = [&](const LaserScannerModel& model, const Eigen::Isometry3d& T_base_sensor) {
    for (const TracedRay& ray : model.trace(world, T_base_sensor)) {
      if (ray.status != RayStatus::valid || ray.surface != SurfaceKind::pellet) continue;
      const Eigen::Vector3d p_base = T_base_sensor * ray.p_sensor_mm;
      const int cell = grid.index(p_base.x(), p_base.y());
      if (cell < 0) continue;
      // Only the pellet's top surface (as seen from straight above) counts as its upward surface.
      const auto top = top_hit(pellets[static_cast<std::size_t>(ray.pellet_index)], p_base.x(), p_base.y());
      if (!top || std::abs(top->z - p_base.z()) >= 0.5) continue;
      grid.lit_pellet[static_cast<std::size_t>(cell)] = ray.pellet_index;
      const Cylinder& c = pellets[static_cast<std::size_t>(ray.pellet_index)];
      if (std::abs((p_base - c.center_mm).dot(c.axis)) > 0.5 * c.length_mm - 1.0) {
        out.end_observed[static_cast<std::size_t>(ray.pellet_index)] = 1;
      }
    }
  };
  const Eigen::Isometry3d T_flange_sensor = to_isometry(config.scanner.T_flange_sensor);
  for (int sweep = 0; sweep < sweeps; ++sweep) {
    sim::SweepPlan plan = sim::sweep_over_bin(config, speed_mm_s, config.scanner.profile_rate_hz);
    plan.seed = seed + 1000 * static_cast<std::uint64_t>(sweep);
    if (sweep == 1) {
      // Sensor turned about its own z axis (which points straight down): same line, detector opposite.
      const Eigen::Vector3d sensor_origin = plan.T_base_flange_start * T_flange_sensor.translation();
      const Eigen::Matrix3d R_turned = Eigen::AngleAxisd(3.14159265358979323846, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
                                       plan.T_base_flange_start.linear();
      plan.T_base_flange_start.linear() = R_turned;
      plan.T_base_flange_start.translation() = sensor_origin - R_turned * T_flange_sensor.translation();
    }
    const sim::SimulatedScan scan = sim::simulate_scan(config, world, plan, plan.seed, observe);
    // Latency calibration against the simulator's true shutter times, as sim-scan does by default.
    AssemblyOptions options = assembly_options_from_config(config);
    options.time_offset_ns = sim::calibrated_time_offset_ns(scan, options.clock);
    const PointCloud cloud = assemble_scan(scan.profiles, scan.sweep.flange_poses, options).cloud;
    out.cloud.points_base_mm.insert(out.cloud.points_base_mm.end(), cloud.points_base_mm.begin(), cloud.points_base_mm.end());
    out.views.push_back(scan_view_from_pose(plan.T_base_flange_start * T_flange_sensor,
                                            config.scanner.detector_p_sensor_mm, plan.direction_base));
  }
  out.observed_fraction = observed_fractions(pellets, grid, config.scanner.max_incidence_deg);
  return out;
}

SimScene make_sim_scene(const CellConfig& config, const PelletSpec& pellet, int pellets, std::uint64_t seed,
                        double speed_mm_s, int sweeps) {
  sim::PileOptions options;
  options.pellets = std::min(pellets, sim::max_pellets_for_bin(pellet, config.bin));
  options.seed = seed;
  const sim::Scene scene = sim::generate_pile(options, pellet, config.bin, config.classification);
  return scan_sim_pellets(config, sim::pellet_cylinders(scene), seed, speed_mm_s, sweeps);
}

}  // namespace pelletcell::eval
