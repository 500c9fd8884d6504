#include "core/detection/model/model_detector.h"

#include <algorithm>
#include <cmath>
#include <optional>

#include "core/common/error.h"
#include "core/geometry/cylinder_surface.h"
#include "core/detection/common/height_grid.h"
#include "core/detection/common/regions.h"
#include "core/detection/common/surface_normals.h"
#include "core/detection/model/pellet_fit.h"
#include "core/detection/model/proposals.h"

namespace pelletcell {
namespace model {

ModelParams derive_params(const DetectionParams& in, double point_spacing_mm, double cell_mm) {
  ModelParams p;
  p.radius_mm = 0.5 * in.pellet.diameter_mm;
  p.length_mm = in.pellet.length_mm;
  p.bin = in.bin;
  p.views = in.views;
  // About 24 cells across a pellet: fine enough for the rim, coarse enough to average noise.
  p.cell_mm = cell_mm > 0 ? cell_mm : std::clamp(in.pellet.diameter_mm / 24.0, 0.25, 0.5);
  p.normal_window_cells = 2;
  p.variation_step_cells = std::max(1, static_cast<int>(std::lround(1.0 / p.cell_mm)));
  p.rim_bias_mm = 0.3 * point_spacing_mm;
  const double cell_area = p.cell_mm * p.cell_mm;
  p.min_support_cells = std::max(12, static_cast<int>(0.12 * 3.14159 * p.radius_mm * p.radius_mm / cell_area));
  return p;
}

namespace {

void validate(const DetectionParams& in) {
  if (!(in.pellet.diameter_mm > 0) || !(in.pellet.length_mm > 0)) {
    throw Error("model detector: pellet diameter and length must be positive");
  }
}

bool outside_bin(const Cylinder& c, const BinSpec& bin) {
  if (lowest_z(c) < bin.floor_z_mm - 1.5) return true;
  if (!(bin.x_min_mm < bin.x_max_mm) || !(bin.y_min_mm < bin.y_max_mm)) return false;
  const Eigen::Vector3d h = half_extents(c);
  constexpr double kSlack = 1.5;
  return c.center_mm.x() - h.x() < bin.x_min_mm - kSlack || c.center_mm.x() + h.x() > bin.x_max_mm + kSlack ||
         c.center_mm.y() - h.y() < bin.y_min_mm - kSlack || c.center_mm.y() + h.y() > bin.y_max_mm + kSlack;
}

constexpr double kMaxRowHoles = 0.05;
constexpr double kMaxCellMm = 0.6;

HeightGrid make_grid(const PointCloud& cloud, const DetectionParams& in, double cell_mm) {
  HeightGridParams gp;
  gp.cell_mm = cell_mm;
  if (in.bin.wall_height_mm > 0) {
    gp.max_height_mm = in.bin.wall_height_mm + 3 * std::max(in.pellet.diameter_mm, in.pellet.length_mm);
  }
  return HeightGrid(cloud, in.bin, gp);
}

// Share of empty cells between two occupied neighbours (in x or in y), per occupied cell. A swept
// scanner samples rows (profile spacing = speed / rate, 0.5 mm at 250 mm/s and 500 Hz) much
// further apart than the points along a row: cells finer than the row spacing leave every
// other column empty, and normals, patches and supports all break up.
double row_hole_fraction(const HeightGrid& grid) {
  int holes = 0, occupied = 0;
  for (int iy = 1; iy + 1 < grid.ny(); ++iy)
    for (int ix = 1; ix + 1 < grid.nx(); ++ix) {
      const int i = grid.index(ix, iy);
      if (grid.is_object(i)) {
        ++occupied;
        continue;
      }
      if (grid.has_point(i)) continue;
      const bool x_gap = grid.is_object(grid.index(ix - 1, iy)) && grid.is_object(grid.index(ix + 1, iy));
      const bool y_gap = grid.is_object(grid.index(ix, iy - 1)) && grid.is_object(grid.index(ix, iy + 1));
      holes += x_gap || y_gap;
    }
  return occupied > 0 ? double(holes) / occupied : 0.0;
}

bool same_pellet(const Cylinder& a, const Cylinder& b) {
  return (a.center_mm - b.center_mm).norm() < a.radius_mm && axis_angle_deg(a.axis, b.axis) < 25;
}

// Accepted pellets touch; closer than this they overlap.
constexpr double kContactMm = 0.2;

bool fits_among(const Cylinder& pose, const std::vector<model::FitResult*>& accepted, double max_penetration_mm) {
  const double reach = pose.length_mm + 2 * pose.radius_mm;
  for (const auto* other : accepted) {
    if ((pose.center_mm - other->pose.center_mm).norm() > reach) continue;
    if (same_pellet(pose, other->pose) || penetration_depth(pose, other->pose, 1.0) > max_penetration_mm) return false;
  }
  return true;
}

// A pellet whose ends are not both in the data may sit anywhere along its axis that keeps the
// observed mantle run on it; where it overlaps an accepted pellet, that solid neighbour bounds
// it: take the nearest position within the run's slide that only touches its neighbours.
void slide_to_fit(model::FitResult& fit, const std::vector<model::FitResult*>& accepted) {
  const double half = 0.5 * fit.pose.length_mm, tolerance = 0.3;
  const double lo = fit.run_hi_mm - half - tolerance, hi = fit.run_lo_mm + half + tolerance;
  constexpr double kStep = 0.1;
  for (double m = kStep; m <= std::max(-lo, hi) + kStep; m += kStep) {
    for (double shift : {-m, m}) {
      if (shift < lo || shift > hi) continue;
      Cylinder moved = fit.pose;
      moved.center_mm += shift * moved.axis;
      if (!fits_among(moved, accepted, kContactMm)) continue;
      fit.pose = moved;
      fit.run_lo_mm -= shift;
      fit.run_hi_mm -= shift;
      return;
    }
  }
}

class ModelDetector final : public Detector {
 public:
  std::string_view name() const override { return "model"; }

  std::vector<Detection> detect(const PointCloud& cloud, const DetectionParams& in) override {
    validate(in);
    ModelParams params = derive_params(in, 0.1);
    std::optional<HeightGrid> sampled(make_grid(cloud, in, params.cell_mm));
    // Sparse rows: coarser cells (up to 0.6 mm, still 13 across the smallest pellet we handle).
    for (int attempt = 0; attempt < 2 && row_hole_fraction(*sampled) > kMaxRowHoles && params.cell_mm < kMaxCellMm; ++attempt) {
      params = derive_params(in, 0.1, std::min(kMaxCellMm, 1.35 * params.cell_mm));
      sampled.emplace(make_grid(cloud, in, params.cell_mm));
    }
    const HeightGrid& grid = *sampled;
    params.rim_bias_mm = 0.3 * grid.point_spacing_mm();
    const auto normals = estimate_normals(grid, params.normal_window_cells);
    const auto variation = normal_variation(grid, normals, params.variation_step_cells);

    const double cell_area = params.cell_mm * params.cell_mm;
    PlanarGrowParams pp;
    pp.min_cells = std::max(8, static_cast<int>(0.1 * 3.14159 * params.radius_mm * params.radius_mm / cell_area));
    const auto caps = grow_planar_regions(grid, normals, variation, pp);
    std::vector<char> in_cap(grid.size(), 0);
    std::vector<Cylinder> hypotheses;
    for (const auto& region : caps) {
      const auto found = propose_from_cap(grid, region, params);
      hypotheses.insert(hypotheses.end(), found.begin(), found.end());
      if (!found.empty()) for (int i : region.cells) in_cap[i] = 1;
    }
    SmoothGrowParams sp;
    sp.min_cells = std::max(8, static_cast<int>(0.05 * 2 * params.radius_mm * params.length_mm / cell_area));
    for (const auto& region : grow_smooth_regions(grid, normals, in_cap, sp)) {
      const auto found = propose_from_mantle(grid, normals, region, params);
      hypotheses.insert(hypotheses.end(), found.begin(), found.end());
    }

    std::vector<model::FitResult> fits;
    fits.reserve(hypotheses.size());
    for (const auto& h : hypotheses) {
      // A tilted pellet is proposed by its cap and by its mantle: fit it once.
      const bool known = std::any_of(fits.begin(), fits.end(), [&](const auto& f) {
        return f.rms_mm < 0.05 && f.rim_rms_mm < 0.1 && (f.pose.center_mm - h.center_mm).norm() < 0.3 * params.radius_mm &&
               axis_angle_deg(f.pose.axis, h.axis) < 8;
      });
      if (known) continue;
      auto fit = fit_pellet(grid, h, params);
      if (fit.plausible && !outside_bin(fit.pose, in.bin)) fits.push_back(std::move(fit));
    }
    std::sort(fits.begin(), fits.end(), [](const auto& a, const auto& b) { return a.score > b.score; });
    // Pellets the data places along their axis come first: a guessed one must not push them out.
    std::stable_partition(fits.begin(), fits.end(), [](const auto& f) { return !f.axial_guessed; });

    std::vector<model::FitResult*> accepted;
    for (auto& fit : fits) {
      if (fit.axial_guessed && !fits_among(fit.pose, accepted, kContactMm)) slide_to_fit(fit, accepted);
      if (fits_among(fit.pose, accepted, params.max_penetration_mm)) accepted.push_back(&fit);
    }

    std::vector<Detection> out;
    for (const auto* fit : accepted) {
      Detection d;
      d.pose = fit->pose;
      d.pose.axis = canonical_axis(d.pose.axis);
      d.cls = classify_tilt(tilt_deg(d.pose.axis), in.classification.standing_max_tilt_deg,
                            in.classification.lying_min_tilt_deg);
      d.fit_rms_mm = fit->rms_mm;
      d.support_points = fit->support_points;
      const double fit_quality = std::clamp(1.0 - fit->rms_mm / params.max_fit_rms_mm, 0.0, 1.0);
      d.confidence = std::clamp(fit->exposure.fraction(), 0.0, 1.0) * fit_quality * (fit->axial_observed ? 1.0 : 0.5);
      d.axial_position_observed = fit->axial_observed;
      d.axial_uncertainty_mm = fit->axial_uncertainty_mm;
      if (fit->run_own) {
        const double sign = d.pose.axis.dot(fit->pose.axis) < 0 ? -1.0 : 1.0;
        d.observed_run_lo_mm = std::min(sign * fit->run_lo_mm, sign * fit->run_hi_mm);
        d.observed_run_hi_mm = std::max(sign * fit->run_lo_mm, sign * fit->run_hi_mm);
      }
      out.push_back(d);
    }
    return out;
  }
};

}  // namespace
}  // namespace model

std::unique_ptr<Detector> make_model_detector() { return std::make_unique<model::ModelDetector>(); }

}  // namespace pelletcell
