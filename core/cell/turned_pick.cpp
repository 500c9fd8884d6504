// The turned mantle pick (turned_pick.h).
#include "core/cell/turned_pick.h"

#include <algorithm>
#include <cmath>

#include "core/geometry/cylinder_surface.h"

namespace pelletcell::cell {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kTurnStepDeg = 5;
constexpr double kMaxTurnDeg = 60;
constexpr double kTiltMarginDeg = 2;   // stay this far inside cup_max_tilt
constexpr double kSkipAtContactMm = 2; // the cup's own sag zone on the mantle is not "the path"
constexpr double kSampleMm = 1.0;

double tool_radius(const PickParams& p) { return std::max(0.5 * p.cup_diameter_mm, p.tool_radius_mm); }

}  // namespace

bool tool_path_clear(const std::vector<Detection>& detections, int index, const Eigen::Vector3d& pick_point,
                     const Eigen::Vector3d& approach, const PickParams& params) {
  const Eigen::Vector3d n = approach.normalized();
  const double r = tool_radius(params);
  const double length = params.tool_length_mm > 0 ? params.tool_length_mm : 80.0;
  const BinSpec& bin = params.bin;
  const double wall_top = bin.floor_z_mm + bin.wall_height_mm;
  const double c = params.clearance_mm;
  for (double s = kSkipAtContactMm; s <= length; s += kSampleMm) {
    const Eigen::Vector3d q = pick_point + s * n;
    if (q.z() - r > wall_top) break;  // above the walls from here on (the path rises)
    if (q.x() - r < bin.x_min_mm + c || q.x() + r > bin.x_max_mm - c || q.y() - r < bin.y_min_mm + c ||
        q.y() + r > bin.y_max_mm - c) {
      return false;
    }
  }
  Cylinder tool;
  tool.axis = n;
  tool.radius_mm = r;
  tool.length_mm = length - kSkipAtContactMm;
  tool.center_mm = pick_point + (kSkipAtContactMm + 0.5 * tool.length_mm) * n;
  for (std::size_t i = 0; i < detections.size(); ++i) {
    if (static_cast<int>(i) == index) continue;
    for (const Eigen::Vector3d& p : sample_surface(detections[i].pose, kSampleMm)) {
      if (surface_distance(tool, p) < c) return false;
    }
  }
  return true;
}

std::optional<TurnedPick> turned_mantle_pick(const std::vector<Detection>& detections, int index,
                                             const PickParams& params) {
  if (index < 0 || index >= static_cast<int>(detections.size())) return std::nullopt;
  const Detection& d = detections[static_cast<std::size_t>(index)];
  if (d.cls == PelletClass::standing) return std::nullopt;
  if (!d.axial_position_observed || d.axial_uncertainty_mm > params.max_axial_uncertainty_mm ||
      d.fit_rms_mm > params.max_fit_rms_mm) {
    return std::nullopt;
  }
  const Eigen::Vector3d axis = d.pose.axis.normalized();
  const Eigen::Vector3d top = up_perpendicular(axis);
  const double max_tilt = params.cup_max_tilt_deg - kTiltMarginDeg;
  for (double turn = kTurnStepDeg; turn <= kMaxTurnDeg + 1e-9; turn += kTurnStepDeg) {
    for (double sign : {1.0, -1.0}) {
      const Eigen::Vector3d n = Eigen::AngleAxisd(sign * turn * kPi / 180, axis) * top;
      if (std::acos(std::clamp(n.z(), -1.0, 1.0)) * 180 / kPi > max_tilt) continue;
      const Eigen::Vector3d point = d.pose.center_mm + d.pose.radius_mm * n;
      if (!tool_path_clear(detections, index, point, n, params)) continue;
      if (!lift_hits(detections, index, n, params).empty()) continue;  // lifted out it would push a neighbour
      TurnedPick out;
      out.turn_deg = sign * turn;
      out.candidate.pick_point_mm = point;
      out.candidate.approach = n;
      out.candidate.on_cap = false;
      out.candidate.pickable = true;
      return out;
    }
  }
  return std::nullopt;
}

}  // namespace pelletcell::cell
