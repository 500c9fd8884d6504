#include "core/detection/model/pellet_fit.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <optional>
#include <vector>

#include "core/detection/common/scan_view.h"
#include "core/geometry/cylinder_surface.h"

namespace pelletcell::model {
namespace {

constexpr double kPiHere = std::numbers::pi;

struct CellBox {
  int ix0, iy0, ix1, iy1;
};

CellBox box_around(const HeightGrid& grid, const Eigen::Vector3d& center, double hx, double hy) {
  const double c = grid.cell_mm();
  return {std::max(0, static_cast<int>(std::floor((center.x() - hx - grid.x0()) / c))),
          std::max(0, static_cast<int>(std::floor((center.y() - hy - grid.y0()) / c))),
          std::min(grid.nx() - 1, static_cast<int>(std::floor((center.x() + hx - grid.x0()) / c))),
          std::min(grid.ny() - 1, static_cast<int>(std::floor((center.y() + hy - grid.y0()) / c)))};
}

struct Support {
  std::vector<Eigen::Vector3d> points;
  std::vector<int> cells;
};

Support gather_support(const HeightGrid& grid, const Cylinder& cyl, double gate) {
  Support s;
  const Eigen::Vector3d h = half_extents(cyl);
  const CellBox b = box_around(grid, cyl.center_mm, h.x() + gate, h.y() + gate);
  for (int iy = b.iy0; iy <= b.iy1; ++iy)
    for (int ix = b.ix0; ix <= b.ix1; ++ix) {
      const int i = grid.index(ix, iy);
      if (!grid.is_object(i)) continue;
      const Eigen::Vector3d p = grid.point(i).cast<double>();
      if (std::abs(surface_distance(cyl, p)) > gate) continue;
      if (surface_normal_near(cyl, p).z() < -0.05) continue;  // a face the scanner cannot see
      s.points.push_back(p);
      s.cells.push_back(i);
    }
  return s;
}

// The outermost raw point of the top cap's plane in each angular sector: the observed rim.
std::vector<Eigen::Vector3d> gather_rim(const HeightGrid& grid, const Cylinder& cyl,
                                        const ModelParams& params, double band) {
  std::vector<Eigen::Vector3d> rim;
  const Eigen::Vector3d a = cyl.axis;
  if (a.z() < std::cos(params.max_incidence_deg * kPiHere / 180.0)) return rim;
  const double R = cyl.radius_mm;
  const Eigen::Vector3d cc = cyl.center_mm + 0.5 * cyl.length_mm * a;
  Eigen::Vector3d u, v;
  orthonormal_basis(a, u, v);
  constexpr int kSectors = 64;
  std::array<double, kSectors> best_r;
  std::array<Eigen::Vector3d, kSectors> best_p;
  std::array<bool, kSectors> spoiled{};
  best_r.fill(-1);
  const double hx = R * std::sqrt(std::max(0.0, 1 - a.x() * a.x())) + band;
  const double hy = R * std::sqrt(std::max(0.0, 1 - a.y() * a.y())) + band;
  const CellBox b = box_around(grid, cc, hx, hy);
  const double cell_reach = grid.cell_mm();
  for (int iy = b.iy0; iy <= b.iy1; ++iy)
    for (int ix = b.ix0; ix <= b.ix1; ++ix) {
      const int i = grid.index(ix, iy);
      if (!grid.is_object(i)) continue;
      const Eigen::Vector3d d = grid.point(i).cast<double>() - cc;
      const double axial = d.dot(a);
      const double radial = (d - axial * a).norm();
      if (radial < R - band - cell_reach || radial > R + band + cell_reach) continue;
      for (const auto& pf : grid.samples(i)) {
        const Eigen::Vector3d p = pf.cast<double>();
        const Eigen::Vector3d e = p - cc;
        const double ax = e.dot(a);
        if (std::abs(ax) > 0.25) continue;
        const Eigen::Vector3d in_plane = e - ax * a;
        const double r = in_plane.norm();
        const double phi = std::atan2(in_plane.dot(v), in_plane.dot(u));
        const int k = std::clamp(static_cast<int>((phi + kPiHere) / (2 * kPiHere) * kSectors), 0, kSectors - 1);
        if (r > R + 0.5) {
          if (r < R + band) spoiled[k] = true;  // coplanar surface beyond the rim: not an edge here
          continue;
        }
        if (r > best_r[k]) {
          best_r[k] = r;
          best_p[k] = p;
        }
      }
    }
  for (int k = 0; k < kSectors; ++k) {
    if (spoiled[k] || best_r[k] < R - 0.7) continue;
    if (!params.views.empty()) {
      // Where the rim itself lies in a shadow, the outermost point is the shadow's edge.
      const double phi = -kPiHere + (k + 0.5) * 2 * kPiHere / kSectors;
      const Eigen::Vector3d rim_point = cc + (R + 0.3) * (std::cos(phi) * u + std::sin(phi) * v);
      if (!seen_from_any(grid, params.bin, params.views, rim_point)) continue;
    }
    rim.push_back(best_p[k]);
  }
  return rim;
}

// What lies just beyond one end of the mantle run. Data at or above the pellet's top line: the
// end is occluded. Data below it: the end is real. No data is the usual case (the scan assembly
// removes the floor, and a lying pellet shadows the floor beyond one end), so it counts as a
// real end too, unless something could be casting a shadow over the end: a surface higher than
// the pellet's top within a pellet diameter, or a bin wall (always taller) within two diameters
// that the end faces.
// Then the data may hide more of this pellet and the end proves nothing.
enum class EndEvidence { free, occluded, unknown };

// A bin wall shadows a strip along it: only an end that is near a wall and nearer to it than the
// pellet's centre can be hidden in that strip.
bool faces_near_wall(const HeightGrid& grid, const Eigen::Vector3d& end, const Eigen::Vector3d& centre, double reach) {
  const double x1 = grid.x0() + grid.nx() * grid.cell_mm(), y1 = grid.y0() + grid.ny() * grid.cell_mm();
  auto near = [&](double end_gap, double centre_gap) { return end_gap < reach && end_gap < centre_gap; };
  return near(end.x() - grid.x0(), centre.x() - grid.x0()) || near(x1 - end.x(), x1 - centre.x()) ||
         near(end.y() - grid.y0(), centre.y() - grid.y0()) || near(y1 - end.y(), y1 - centre.y());
}

// `beyond`: just past the end of the mantle run, on the pellet's top line.
bool shadow_caster_near(const HeightGrid& grid, const Eigen::Vector3d& beyond, const Eigen::Vector3d& centre,
                        double diameter) {
  if (faces_near_wall(grid, beyond, centre, 2 * diameter)) return true;
  const CellBox b = box_around(grid, beyond, diameter, diameter);
  for (int iy = b.iy0; iy <= b.iy1; ++iy)
    for (int ix = b.ix0; ix <= b.ix1; ++ix) {
      const int i = grid.index(ix, iy);
      if (grid.is_object(i) && grid.point(i).z() > beyond.z() + 0.5) return true;
    }
  return false;
}

EndEvidence end_evidence(const HeightGrid& grid, const Cylinder& cyl, double t_end, double direction,
                         const ModelParams& params) {
  const Eigen::Vector3d n_up = up_perpendicular(cyl.axis);
  for (double step : {0.6, 1.2}) {
    const Eigen::Vector3d p = cyl.center_mm + (t_end + direction * step) * cyl.axis + cyl.radius_mm * n_up;
    const auto cell = grid.cell_at(p.x(), p.y());
    if (!cell || !grid.has_point(*cell)) continue;
    return grid.point(*cell).z() >= p.z() - 0.5 ? EndEvidence::occluded : EndEvidence::free;
  }
  const Eigen::Vector3d beyond = cyl.center_mm + (t_end + direction * 1.2) * cyl.axis + cyl.radius_mm * n_up;
  if (!params.views.empty()) {
    // Had the pellet gone on, the scan would have seen its top line there: the end is real.
    const Eigen::Vector3d near_end = cyl.center_mm + (t_end + direction * 0.6) * cyl.axis + cyl.radius_mm * n_up;
    const bool seen = seen_from_any(grid, params.bin, params.views, near_end) &&
                      seen_from_any(grid, params.bin, params.views, beyond);
    return seen ? EndEvidence::free : EndEvidence::unknown;
  }
  return shadow_caster_near(grid, beyond, cyl.center_mm, 2 * cyl.radius_mm) ? EndEvidence::unknown : EndEvidence::free;
}

// The mantle run is longer than a pellet (another surface continues it, or pellets end to end):
// the window of one length holding the most points tightly on this cylinder is the pellet.
double densest_window(const HeightGrid& grid, const Cylinder& cyl, const std::vector<std::pair<double, int>>& ts,
                      std::size_t first, std::size_t last) {
  std::vector<double> tight;
  for (std::size_t k = first; k <= last; ++k) {
    const Eigen::Vector3d d = grid.point(ts[k].second).cast<double>() - cyl.center_mm;
    const double t = d.dot(cyl.axis);
    if (std::abs((d - t * cyl.axis).norm() - cyl.radius_mm) < 0.1) tight.push_back(t);
  }
  if (tight.empty()) return 0.0;
  std::sort(tight.begin(), tight.end());
  std::size_t best_lo = 0, best_n = 0, hi = 0;
  for (std::size_t lo = 0; lo < tight.size(); ++lo) {
    while (hi < tight.size() && tight[hi] <= tight[lo] + cyl.length_mm) ++hi;
    if (hi - lo > best_n) best_n = hi - lo, best_lo = lo;
  }
  return 0.5 * (tight[best_lo] + tight[best_lo + best_n - 1]);
}

// Position along the axis for a pellet whose top cap is not seen: from the mantle extent.
struct AxialPlacement {
  bool observed = true;
  bool guessed = false;  // from a shadowed end or the middle (not from a window of a longer run)
  double uncertainty_mm = 0;
  double run_lo = 0, run_hi = 0;  // relative to the placed centre
  bool run_own = false;           // the run is no longer than the pellet: its own surface
};

// An end proven real fixes the position to about this (raw-point extent against the true end).
constexpr double kEndPlacementMm = 0.3;

// The largest run of mantle points along the axis (cells on the cylinder's upper half, no gap
// longer than max_gap), its ends refined from raw points. `min_up`: only points whose direction
// from the axis is within acos(min_up) of the upward perpendicular count.
struct MantleRun {
  std::vector<std::pair<double, int>> ts;  // (t, cell) of every candidate cell, sorted by t
  std::size_t first = 0, last = 0;         // the run within ts
  double t_lo = 0, t_hi = 0;
  bool valid = false;
  double extent() const { return t_hi - t_lo; }
};

// `reach`: how far from the centre along the axis cells count (0: 0.75 L + 2 mm, a pellet and a
// half of mantle around it).
MantleRun mantle_run(const HeightGrid& grid, const Cylinder& cyl, double min_up, double reach = 0) {
  MantleRun run;
  const double R = cyl.radius_mm, L = cyl.length_mm;
  if (reach <= 0) reach = 0.75 * L + 2;
  const Eigen::Vector3d a = cyl.axis;
  const Eigen::Vector3d up = up_perpendicular(a);
  Cylinder longer = cyl;
  longer.length_mm = 2 * reach;
  const Eigen::Vector3d h = half_extents(longer);
  const CellBox b = box_around(grid, cyl.center_mm, h.x(), h.y());
  auto& ts = run.ts;
  for (int iy = b.iy0; iy <= b.iy1; ++iy)
    for (int ix = b.ix0; ix <= b.ix1; ++ix) {
      const int i = grid.index(ix, iy);
      if (!grid.is_object(i)) continue;
      const Eigen::Vector3d d = grid.point(i).cast<double>() - cyl.center_mm;
      const double t = d.dot(a);
      const Eigen::Vector3d radial = d - t * a;
      const double r = radial.norm();
      if (std::abs(r - R) > 0.35 || std::abs(t) > reach) continue;
      if (radial.z() < 0 || radial.dot(up) < min_up * r) continue;
      ts.emplace_back(t, i);
    }
  if (ts.size() < 5) return run;
  std::sort(ts.begin(), ts.end());
  const double max_gap = std::max(1.5, 3 * grid.cell_mm());
  std::size_t best_first = 0, best_count = 0, first = 0;
  for (std::size_t k = 1; k <= ts.size(); ++k) {
    if (k == ts.size() || ts[k].first - ts[k - 1].first > max_gap) {
      if (k - first > best_count) {
        best_first = first;
        best_count = k - first;
      }
      first = k;
    }
  }
  if (best_count < 5) return run;
  run.first = best_first;
  run.last = best_first + best_count - 1;
  double t_lo = ts[run.first].first, t_hi = ts[run.last].first;
  // The extreme raw points are closer to the true ends than the cell means.
  const double end_cells = 1.5 * grid.cell_mm();
  for (std::size_t k = run.first; k <= run.last; ++k) {
    const auto [t_cell, i] = ts[k];
    if (t_cell > t_lo + end_cells && t_cell < t_hi - end_cells) continue;
    for (const auto& pf : grid.samples(i)) {
      const Eigen::Vector3d d = pf.cast<double>() - cyl.center_mm;
      const double t = d.dot(a);
      const Eigen::Vector3d radial = d - t * a;
      const double r = radial.norm();
      if (std::abs(r - R) > 0.3 || (min_up > 0 && radial.dot(up) < min_up * r)) continue;
      if (t_cell <= t_lo + end_cells) t_lo = std::min(t_lo, t);
      if (t_cell >= t_hi - end_cells) t_hi = std::max(t_hi, t);
    }
  }
  run.t_lo = t_lo;
  run.t_hi = t_hi;
  run.valid = true;
  return run;
}

// Points of the upper mantle within this angle of the top line: the band where a neighbour's
// surface rarely meets this cylinder's (see place_along_axis).
constexpr double kTopBandDeg = 35.0;
// A pellet end to end with this one but offset across by s (a few mm) meets its extended
// cylinder at asin(s / 2R) from the top, inside the 35 deg band (24 deg at s = 4.9 mm, seed 5's
// pair): the band about the top line itself (15 deg, ~1.5 mm either side for R = 6, still 3+
// cells across) leaves it out down to s = 2 R sin 15 deg = 3.1 mm.
constexpr double kTopLineDeg = 15.0;

// Two pellets end to end on one line (touching, or a gap the run bridges) continue each other's
// mantle through the top line: no band tells them apart, but the run they share says where they
// are. Two pellets of length L span 2 L plus the gap; when the whole run is that long (-0.6 mm:
// the outermost samples lie a little inside the ends; + the widest gap a run bridges) and both
// of its ends are free, one pellet lies at each end, L long from it, whatever the gap. The
// pellet takes the end nearest its window, if its own top line runs over that whole length (a
// neighbour's surface meeting the extended cylinder does so off the top). Three or more in a
// row, a shadowed or occluded end, or pellets at an angle (the run leaves the cylinder) stay
// guesses. Returns the centre along the axis, or nothing.
struct EndToEndSlot {
  double t_c = 0;
  bool from_lo = true;  // placed from the run's low end (the neighbour lies beyond its high end)
};

std::optional<EndToEndSlot> end_to_end_slot(const HeightGrid& grid, const Cylinder& cyl, const ModelParams& params,
                                            double t_window) {
  const double L = cyl.length_mm;
  const double reach = 1.5 * L + 2;  // the neighbour's far end, from anywhere on this pellet
  const MantleRun full = mantle_run(grid, cyl, 0.0, reach);
  if (!full.valid || t_window < full.t_lo || t_window > full.t_hi) return std::nullopt;
  const double bridged_gap = std::max(1.5, 3 * grid.cell_mm());  // as mantle_run's max_gap
  if (full.extent() < 2 * L - 0.6 || full.extent() > 2 * L + bridged_gap) return std::nullopt;
  if (end_evidence(grid, cyl, full.t_lo, -1, params) != EndEvidence::free ||
      end_evidence(grid, cyl, full.t_hi, +1, params) != EndEvidence::free)
    return std::nullopt;
  const double lo_slot = full.t_lo + 0.5 * L, hi_slot = full.t_hi - 0.5 * L;
  const bool from_lo = std::abs(t_window - lo_slot) <= std::abs(t_window - hi_slot);
  const double slot = from_lo ? lo_slot : hi_slot;
  const MantleRun line = mantle_run(grid, cyl, std::cos(kTopLineDeg * kPiHere / 180.0), reach);
  if (!line.valid) return std::nullopt;
  const double from = slot - 0.5 * L + 0.6, to = slot + 0.5 * L - 0.6;
  double last = -1e300;
  bool started = false;
  for (const auto& [t, cell] : line.ts) {
    if (t < from - bridged_gap || t > to + bridged_gap) continue;
    if (!started) {
      if (t > from) return std::nullopt;
      started = true;
    } else if (t - last > bridged_gap) {
      return std::nullopt;
    }
    last = t;
  }
  if (!started || last < to) return std::nullopt;
  return EndToEndSlot{slot, from_lo};
}

void place_along_axis(const HeightGrid& grid, Cylinder& cyl, const ModelParams& params, AxialPlacement& placement) {
  const double L = cyl.length_mm;
  const Eigen::Vector3d a = cyl.axis;
  MantleRun run = mantle_run(grid, cyl, 0.0);
  if (!run.valid) return;
  if (run.extent() > L + 1.0) {
    // A run longer than a pellet usually picks up a neighbour's surface where it meets this
    // cylinder's: a parallel pellet beside an end (offset s across: along the line at
    // asin(s / 2R) from the top, 65 deg at s = 11 mm) or a crosswise one at an end (where
    // |offset across| = |distance from its axis|, at least R - band beyond the end in the band).
    // This pellet's own mantle runs through the top band over its whole visible length; the
    // neighbour's rarely does, so the run of the band alone is the pellet's own when it is one
    // pellet long (+1 / -0.6 mm: the whole pellet seen). Shorter, it proves nothing more than the
    // long run did (a short band run placed from one end was 1.7 mm off). A collinear neighbour
    // continues the band too and stays a guess.
    for (double band_deg : {kTopBandDeg, kTopLineDeg}) {
      MantleRun top = mantle_run(grid, cyl, std::cos(band_deg * kPiHere / 180.0));
      if (top.valid && top.extent() <= L + 1.0 && top.extent() >= L - 0.6) {
        run = std::move(top);
        break;
      }
    }
  }
  const auto& ts = run.ts;
  const std::size_t best_first = run.first, best_last = run.last;
  const double t_lo = run.t_lo, t_hi = run.t_hi;
  const double extent = t_hi - t_lo;
  const double slack = 0.5 * std::max(0.0, L - extent);  // how far the data lets the pellet slide
  double t_c;
  placement.observed = true;
  placement.uncertainty_mm = std::min(slack, kEndPlacementMm);
  // The end with the stronger proof of being real fixes the pellet; equal proof: the middle.
  // Only a free end is proof: a shadowed one may hide more of the pellet.
  auto strength = [](EndEvidence e) { return e == EndEvidence::free ? 2 : e == EndEvidence::unknown ? 1 : 0; };
  if (extent >= L - 0.6 && extent <= L + 1.0) {
    t_c = 0.5 * (t_lo + t_hi);
    // Longer than a pellet by more than its ends scatter: a neighbour's surface goes on from one
    // end, so the middle may be off by half the excess (a band run of L + 1 was 0.5 mm off, seed
    // 5). Placing from the free end instead made the evaluator's centre RMS worse (0.088 -> 0.089,
    // no view 0.122 -> 0.128): a real end against a taller neighbour reads as occluded.
    if (extent > L + kEndPlacementMm) placement.uncertainty_mm = 0.5 * (extent - L);
  } else if (extent > L + 1.0) {
    // The run goes on into a neighbour: the best window is a good guess, not proof of an end.
    t_c = densest_window(grid, cyl, ts, best_first, best_last);
    if (const auto slot = end_to_end_slot(grid, cyl, params, t_c)) {
      cyl.center_mm += slot->t_c * a;
      // From one end alone: its outermost sample lies up to a row inside it (0.3 mm seen at
      // 250 mm/s along the sweep); the grid's cells are no finer than the rows.
      const double u = std::max(kEndPlacementMm, grid.cell_mm());
      placement.uncertainty_mm = u;
      // Its own stretch of the shared run: from its end to the joint, less what the pellet may
      // lie further out than its measured end.
      placement.run_lo = slot->from_lo ? -0.5 * L : -0.5 * L + u;
      placement.run_hi = slot->from_lo ? 0.5 * L - u : 0.5 * L;
      placement.run_own = true;
      return;
    }
    placement.observed = false;
    placement.uncertainty_mm = 0.5 * (extent - L);
  } else {
    const int hi = strength(end_evidence(grid, cyl, t_hi, +1, params)), lo = strength(end_evidence(grid, cyl, t_lo, -1, params));
    if (hi > lo) {
      t_c = t_hi - 0.5 * L;
    } else if (lo > hi) {
      t_c = t_lo + 0.5 * L;
    } else {
      t_c = 0.5 * (t_lo + t_hi);
    }
    if (hi == lo) {  // the middle: off by up to the slack either way
      placement.observed = hi == 2 && slack <= 1.0;
      placement.uncertainty_mm = slack;
    } else if (std::max(hi, lo) < 2) {  // from a shadowed end: anywhere in the slide
      placement.observed = false;
      placement.uncertainty_mm = 2 * slack;
    }
    placement.guessed = !placement.observed;
  }
  cyl.center_mm += t_c * a;
  placement.run_lo = t_lo - t_c;
  placement.run_hi = t_hi - t_c;
  placement.run_own = extent <= L + 1.0;
}

Cylinder perturbed(const Cylinder& c, const Eigen::Matrix<double, 5, 1>& d, const Eigen::Vector3d& u,
                   const Eigen::Vector3d& v) {
  Cylinder out = c;
  out.center_mm += d.head<3>();
  out.axis = (c.axis + d(3) * u + d(4) * v).normalized();
  return out;
}

double tukey_weight(double r, double c) {
  if (std::abs(r) >= c) return 0;
  const double q = 1 - (r / c) * (r / c);
  return q * q;
}

// One robust Gauss-Newton step on surface points and rim points.
void gauss_newton_step(Cylinder& cyl, const std::vector<Eigen::Vector3d>& surface,
                       const std::vector<Eigen::Vector3d>& rim, double rim_radius, double sigma_floor) {
  Eigen::Vector3d u, v;
  orthonormal_basis(cyl.axis, u, v);
  auto residuals = [&](const Cylinder& c, std::vector<double>& r) {
    r.clear();
    for (const auto& p : surface) r.push_back(surface_distance(c, p));
    const Eigen::Vector3d cc = c.center_mm + 0.5 * c.length_mm * c.axis;
    for (const auto& p : rim) {
      const Eigen::Vector3d e = p - cc;
      r.push_back((e - e.dot(c.axis) * c.axis).norm() - rim_radius);
    }
  };
  std::vector<double> r0;
  residuals(cyl, r0);
  if (r0.size() < 6) return;
  // Separate robust scales: the many surface points must not make the few rim points outliers.
  auto tukey_scale = [&](std::size_t from, std::size_t to) {
    if (to <= from) return 1.0;
    std::vector<double> a;
    for (std::size_t k = from; k < to; ++k) a.push_back(std::abs(r0[k]));
    std::nth_element(a.begin(), a.begin() + a.size() / 2, a.end());
    return 4.685 * std::max(sigma_floor, 1.4826 * a[a.size() / 2]);
  };
  const double c_surface = tukey_scale(0, surface.size());
  const double c_rim = tukey_scale(surface.size(), r0.size());
  std::array<std::vector<double>, 5> rj;
  const std::array<double, 5> h = {1e-4, 1e-4, 1e-4, 1e-5, 1e-5};
  for (int j = 0; j < 5; ++j) {
    Eigen::Matrix<double, 5, 1> d = Eigen::Matrix<double, 5, 1>::Zero();
    d(j) = h[j];
    residuals(perturbed(cyl, d, u, v), rj[j]);
  }
  Eigen::Matrix<double, 5, 5> H = Eigen::Matrix<double, 5, 5>::Zero();
  Eigen::Matrix<double, 5, 1> g = Eigen::Matrix<double, 5, 1>::Zero();
  for (std::size_t k = 0; k < r0.size(); ++k) {
    const double w = tukey_weight(r0[k], k < surface.size() ? c_surface : c_rim);
    if (w <= 0) continue;
    Eigen::Matrix<double, 5, 1> J;
    for (int j = 0; j < 5; ++j) J(j) = (rj[j][k] - r0[k]) / h[j];
    H += w * J * J.transpose();
    g += w * J * r0[k];
  }
  const double damping = 1e-6 * std::max(1e-9, H.diagonal().maxCoeff());
  H.diagonal().array() += damping;
  Eigen::Matrix<double, 5, 1> step = -H.ldlt().solve(g);
  if (!step.allFinite()) return;
  // Never jump: a hypothesis moves at most a few mm / degrees per step.
  const double move = step.head<3>().norm();
  if (move > 2.0) step.head<3>() *= 2.0 / move;
  const double turn = step.tail<2>().norm();
  if (turn > 0.2) step.tail<2>() *= 0.2 / turn;
  cyl = perturbed(cyl, step, u, v);
  cyl.axis = canonical_axis(cyl.axis);
}

bool count_cap_support(const Cylinder& cyl, const std::vector<Eigen::Vector3d>& pts, int needed) {
  int n = 0;
  for (const auto& p : pts) {
    const Eigen::Vector3d d = p - cyl.center_mm;
    const double t = d.dot(cyl.axis);
    if (std::abs(t - 0.5 * cyl.length_mm) < 0.4 && (d - t * cyl.axis).norm() < cyl.radius_mm - 0.5) ++n;
  }
  return n >= needed;
}

}  // namespace

FitResult fit_pellet(const HeightGrid& grid, const Cylinder& initial, const ModelParams& params) {
  FitResult result;
  Cylinder cyl = initial;
  cyl.axis = canonical_axis(cyl.axis);
  // Wide gates and scales first (the hypothesis may be off by a millimetre), then tight.
  const std::array<double, 9> gates = {2.0, 1.0, 0.7, 0.5, 0.5, 0.5, 0.4, 0.4, 0.4};
  std::vector<Eigen::Vector3d> rim;
  AxialPlacement placement;
  for (std::size_t it = 0; it < gates.size(); ++it) {
    const Support s = gather_support(grid, cyl, gates[it]);
    if (s.points.size() < 6) break;
    rim = it >= 1 ? gather_rim(grid, cyl, params, it <= 2 ? 1.5 : 0.8) : std::vector<Eigen::Vector3d>{};
    result.cap_seen = rim.size() >= 12 || count_cap_support(cyl, s.points, 20);
    const Cylinder before = cyl;
    gauss_newton_step(cyl, s.points, rim, params.radius_mm - params.rim_bias_mm,
                      it < 6 ? gates[it] / 6 : 0.02);
    placement = AxialPlacement{};
    if (!result.cap_seen) place_along_axis(grid, cyl, params, placement);
    const bool settled = (cyl.center_mm - before.center_mm).norm() < 0.002 &&
                         axis_angle_deg(cyl.axis, before.axis) < 0.01;
    if (settled && it >= 6) break;
  }
  result.pose = cyl;
  result.axial_observed = placement.observed;
  result.axial_guessed = placement.guessed;
  result.axial_uncertainty_mm = placement.uncertainty_mm;
  result.run_lo_mm = placement.run_lo;
  result.run_hi_mm = placement.run_hi;
  result.run_own = placement.run_own;
  result.rim_points = static_cast<int>(rim.size());
  const Support final_support = gather_support(grid, cyl, params.support_tolerance_mm);
  double sq = 0;
  for (std::size_t k = 0; k < final_support.points.size(); ++k) {
    sq += std::pow(surface_distance(cyl, final_support.points[k]), 2);
    result.support_points += grid.count(final_support.cells[k]);
  }
  result.support_cells = static_cast<int>(final_support.points.size());
  result.rms_mm = result.support_cells > 0 ? std::sqrt(sq / result.support_cells) : 1e9;
  // The rim decides a cap's position in its plane: a disc shifted over a coplanar neighbour
  // fits the plane as well but not the rim.
  const auto final_rim = gather_rim(grid, cyl, params, 0.8);
  double rim_sq = 0;
  const Eigen::Vector3d cap_centre = cyl.center_mm + 0.5 * cyl.length_mm * cyl.axis;
  for (const auto& p : final_rim) {
    const Eigen::Vector3d e = p - cap_centre;
    rim_sq += std::pow((e - e.dot(cyl.axis) * cyl.axis).norm() - (params.radius_mm - params.rim_bias_mm), 2);
  }
  result.rim_rms_mm = final_rim.size() >= 8 ? std::sqrt(rim_sq / final_rim.size()) : 0.0;
  ExposureParams ep;
  ep.max_incidence_deg = params.max_incidence_deg;
  result.exposure = pellet_exposure(grid, cyl, ep);
  const double expected = std::max(1, result.exposure.expected_cells);
  const double see_through = result.exposure.see_through_cells / expected;
  result.plausible = result.support_cells >= params.min_support_cells &&
                     result.rms_mm <= params.max_fit_rms_mm &&
                     see_through <= params.max_see_through_share;
  // Of two fits of one pellet the one that explains the points better wins.
  result.score = result.support_cells * (1.0 - 2.0 * see_through) * (result.axial_guessed ? 0.7 : 1.0) /
                 (1.0 + result.rms_mm / 0.05) / (1.0 + result.rim_rms_mm / 0.1);
  return result;
}

}  // namespace pelletcell::model
