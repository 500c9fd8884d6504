// The faces one pellet offers the suction cup, judged on that pellet alone (faces.h).
#include "core/picking/faces.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/geometry/cylinder_surface.h"

namespace pelletcell::picking {
namespace {

// The cup rim keeps this far inside the stretch of mantle the data shows.
constexpr double kRunMarginMm = 0.5;

std::string axial_problem(const Detection& d) {
  std::ostringstream m;
  m << "position along the axis " << (d.axial_position_observed ? "uncertain" : "not in the data") << " (+-"
    << std::lround(10 * d.axial_uncertainty_mm) / 10.0 << " mm)";
  return m.str();
}

// Where the pellet can really be along its axis, from the mantle stretch the data shows: that
// stretch lies on it, so its centre is within [run_hi - L/2, run_lo + L/2] of the detection's.
double slack_from_run(const Detection& d) {
  const double half = 0.5 * d.pose.length_mm;
  return std::max(std::abs(d.observed_run_hi_mm - half), std::abs(d.observed_run_lo_mm + half));
}

bool has_run(const Detection& d) { return d.observed_run_hi_mm > d.observed_run_lo_mm; }

}  // namespace

double tilt_from_vertical_deg(const Eigen::Vector3d& n) {
  return std::acos(std::clamp(n.normalized().z(), -1.0, 1.0)) * 180.0 / 3.14159265358979323846;
}

Face cap_face(const Cylinder& c, const PickParams& p) {
  Face f{c.center_mm + 0.5 * c.length_mm * c.axis, c.axis, true, "", 0};
  const double cup_r = 0.5 * p.cup_diameter_mm;
  if (cup_r > c.radius_mm - p.face_margin_mm) f.problem = "cup wider than the cap";
  return f;
}

Face mantle_face(const Cylinder& c, const PickParams& p, double turn_deg) {
  const Eigen::Vector3d n =
      Eigen::AngleAxisd(turn_deg * 3.14159265358979323846 / 180, c.axis.normalized()) * up_perpendicular(c.axis);
  Face f{c.center_mm + c.radius_mm * n, n, false, "", 0, turn_deg};
  const double cup_r = 0.5 * p.cup_diameter_mm, R = c.radius_mm;
  const double sag = cup_r >= R ? 1e9 : R - std::sqrt(R * R - cup_r * cup_r);
  if (sag > p.mantle_sag_tolerance_mm) {
    std::ostringstream m;
    m << "cup does not seal on the mantle (sag " << std::min(sag, 99.0) << " mm)";
    f.problem = m.str();
  } else if (cup_r > 0.5 * c.length_mm - p.face_margin_mm) {
    f.problem = "cup longer than the mantle";
  }
  return f;
}

bool axial_guessed(const Detection& d, const PickParams& p) {
  return !d.axial_position_observed || d.axial_uncertainty_mm > p.max_axial_uncertainty_mm;
}

void place_on_observed_run(Face& f, const Detection& d, const PickParams& p) {
  if (!f.problem.empty()) return;
  if (f.on_cap || !has_run(d)) {
    f.problem = axial_problem(d);
    return;
  }
  const double inset = 0.5 * p.cup_diameter_mm + p.face_margin_mm + kRunMarginMm;
  const double lo = d.observed_run_lo_mm + inset, hi = d.observed_run_hi_mm - inset;
  if (lo > hi) {
    f.problem = axial_problem(d);
    return;
  }
  f.point += 0.5 * (lo + hi) * d.pose.axis;
  f.axial_slack = slack_from_run(d);
}

double wall_gap(const Face& f, double tool_r, const PickParams& p) {
  const BinSpec& b = p.bin;
  if (!(b.x_min_mm < b.x_max_mm) || !(b.y_min_mm < b.y_max_mm)) return 1e9;
  const double top = b.floor_z_mm + (b.wall_height_mm > 0 ? b.wall_height_mm : 3 * p.pellet.length_mm);
  const double above = f.turn_deg != 0 ? tool_r : -1;
  double gap = 1e9;
  for (double t = 0; t <= p.tool_length_mm; t += 1.0) {
    const Eigen::Vector3d q = f.point + t * f.approach;
    if (q.z() - above > top) break;
    gap = std::min({gap, q.x() - b.x_min_mm, b.x_max_mm - q.x(), q.y() - b.y_min_mm, b.y_max_mm - q.y()});
  }
  return gap - tool_r;
}

std::string fit_problem(const Detection& d, const PickParams& p) {
  if (d.fit_rms_mm <= p.max_fit_rms_mm) return {};
  std::ostringstream m;
  m << "weak fit (rms " << std::lround(1000 * d.fit_rms_mm) / 1000.0 << " mm)";
  return m.str();
}

Cylinder possible_extent(const Detection& d, const PickParams& p) {
  Cylinder c = d.pose;
  if (axial_guessed(d, p)) {
    const double slack = has_run(d) ? slack_from_run(d) : d.axial_uncertainty_mm;
    c.length_mm += 2 * std::min(slack, c.length_mm);
  }
  return c;
}

}  // namespace pelletcell::picking
