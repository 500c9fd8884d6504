// The empty-bin proof from the scan of the last batch (empty_proof.h).
#include "core/cell/empty_proof.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

#include "core/cell/scan_views.h"
#include "core/geometry/cylinder_surface.h"

namespace pelletcell::cell {
namespace {

// As the empty-looking rule (scan_cycle.cpp): points this high count, single stray points do not.
constexpr double kAboveFloorMm = 2.0;
constexpr double kWallMarginMm = 2.0;
constexpr int kCellMinPoints = 3;
constexpr double kGridHalfDiagonalMm = 1.4143;  // floor_coverage samples every 2 mm

std::string fixed(double v, int digits = 1) {
  std::ostringstream out;
  out.setf(std::ios::fixed);
  out.precision(digits);
  out << v;
  return out.str();
}

// Rules 2-4 of the proof (docs/cell-controller.md): the batch pellets rest on the floor, every
// point lies on a detection, and every place another pellet could be is seen past them all.
EmptyProof nothing_else(const CellConfig& config, const PointCloud& cloud, const std::vector<Detection>& detections,
                        const std::vector<bool>& in_batch, const std::vector<int>& passes,
                        const EmptyProofLimits& limits) {
  EmptyProof out;
  const BinSpec& bin = config.bin;
  for (std::size_t i = 0; i < detections.size(); ++i) {
    if (!in_batch[i]) continue;
    const Cylinder& c = detections[i].pose;
    const double above = lowest_z(c) - bin.floor_z_mm;
    const double tilt = tilt_deg(c.axis);
    const double off_level = std::min(tilt, std::abs(90.0 - tilt));
    if (std::abs(above) > limits.rest_tolerance_mm || off_level > limits.level_tolerance_deg) {
      out.why = "detection " + std::to_string(i) + " does not rest on the floor (lowest point " + fixed(above) +
                " mm above it, " + fixed(off_level) + " deg off level or upright)";
      return out;
    }
  }
  std::map<std::pair<int, int>, int> cells;
  for (const Eigen::Vector3f& pf : cloud.points_base_mm) {
    if (pf.x() < bin.x_min_mm + kWallMarginMm || pf.x() > bin.x_max_mm - kWallMarginMm) continue;
    if (pf.y() < bin.y_min_mm + kWallMarginMm || pf.y() > bin.y_max_mm - kWallMarginMm) continue;
    if (pf.z() < bin.floor_z_mm + kAboveFloorMm) continue;
    const Eigen::Vector3d p = pf.cast<double>();
    const bool explained = std::any_of(detections.begin(), detections.end(), [&](const Detection& d) {
      return std::abs(surface_distance(d.pose, p)) <= limits.explained_mm;
    });
    if (!explained) ++cells[{static_cast<int>(std::floor(p.x())), static_cast<int>(std::floor(p.y()))}];
  }
  const auto unexplained = std::count_if(cells.begin(), cells.end(),
                                         [](const auto& cell) { return cell.second >= kCellMinPoints; });
  if (unexplained > limits.max_unexplained_cells) {
    out.why = std::to_string(unexplained) + " cells of points no detection explains";
    return out;
  }
  std::vector<Cylinder> occluders;
  for (const Detection& d : detections) occluders.push_back(d.pose);
  const double skip = 0.5 * config.pellet.diameter_mm - kGridHalfDiagonalMm;
  const FloorCoverage coverage = floor_coverage(config, passes, occluders, skip);
  if (!coverage.complete()) {
    out.why = std::to_string(coverage.unseen.size()) + " of " + std::to_string(coverage.samples) +
              " floor samples unseen beside the walls or the detections";
    return out;
  }
  out.holds = true;
  out.why = std::to_string(unexplained) + " unexplained cells, " + std::to_string(coverage.samples) +
            " floor samples all seen";
  return out;
}

std::vector<bool> batch_mask(const std::vector<Detection>& detections, const std::vector<int>& batch) {
  std::vector<bool> in_batch(detections.size(), false);
  for (int d : batch) {
    if (d >= 0 && d < static_cast<int>(detections.size())) in_batch[static_cast<std::size_t>(d)] = true;
  }
  return in_batch;
}

// The face of the pose nearest to vertical: a cap tilts as the axis, the top line of the mantle
// by 90 deg less.
double best_face_tilt_deg(const Cylinder& c) {
  const double tilt = tilt_deg(c.axis);
  return std::min(tilt, 90.0 - tilt);
}

}  // namespace

EmptyProof empty_once_picked(const CellConfig& config, const PointCloud& cloud,
                             const std::vector<Detection>& detections, const std::vector<int>& batch,
                             const std::vector<int>& passes, const EmptyProofLimits& limits) {
  EmptyProof out;
  if (detections.empty()) {
    out.why = "no detections";
    return out;
  }
  const std::vector<bool> in_batch = batch_mask(detections, batch);
  const auto outside = std::count(in_batch.begin(), in_batch.end(), false);
  if (outside > 0) {
    out.why = std::to_string(outside) + " detections not in the batch";
    return out;
  }
  out = nothing_else(config, cloud, detections, in_batch, passes, limits);
  if (out.holds) {
    out.why = std::to_string(detections.size()) + " detections, all in the batch and resting on the floor, " + out.why;
  }
  return out;
}

bool untouched_by_batch(const std::vector<Detection>& detections, const PickPlan& plan, int k,
                        const PickParams& params, std::string* why) {
  constexpr double kUntouchedMm = 2.0;
  const double tool_r = std::max(0.5 * params.cup_diameter_mm, params.tool_radius_mm);
  const double tool_length = params.tool_length_mm > 0 ? params.tool_length_mm : 80.0;
  const std::vector<Eigen::Vector3d> surface = sample_surface(detections[static_cast<std::size_t>(k)].pose, 1.0);
  for (int b : plan.batch) {
    if (b == k) continue;
    const auto bi = static_cast<std::size_t>(b);
    const PickCandidate& pick = plan.picks[bi];
    Cylinder tool;
    tool.axis = pick.approach.normalized();
    tool.radius_mm = tool_r;
    tool.length_mm = tool_length;
    tool.center_mm = pick.pick_point_mm + 0.5 * tool_length * tool.axis;
    for (const Eigen::Vector3d& p : surface) {
      if (surface_distance(detections[bi].pose, p) < kUntouchedMm || surface_distance(tool, p) < kUntouchedMm) {
        if (why) {
          *why = "detection " + std::to_string(k) + " is within " + fixed(kUntouchedMm, 0) + " mm of batch pellet " +
                 std::to_string(b) + " or its tool path";
        }
        return false;
      }
    }
  }
  return true;
}

EmptyProof only_unpickable_left(const CellConfig& config, const PickParams& params, const PointCloud& cloud,
                                const std::vector<Detection>& detections, const PickPlan& plan,
                                const std::vector<int>& passes, const EmptyProofLimits& limits) {
  constexpr double kTiltMarginDeg = 2.0;
  EmptyProof out;
  const std::vector<bool> in_batch = batch_mask(detections, plan.batch);
  std::vector<int> left;
  for (std::size_t k = 0; k < detections.size(); ++k) {
    if (in_batch[k]) continue;
    const Cylinder& kept = detections[k].pose;
    if (best_face_tilt_deg(kept) <= params.cup_max_tilt_deg + kTiltMarginDeg) {
      out.why = "detection " + std::to_string(k) + " is not in the batch and not beyond the cup's tilt";
      return out;
    }
    if (!untouched_by_batch(detections, plan, static_cast<int>(k), params, &out.why)) return out;
    left.push_back(static_cast<int>(k));
  }
  if (left.empty()) {
    out.why = "every detection is in the batch";
    return out;
  }
  out = nothing_else(config, cloud, detections, in_batch, passes, limits);
  if (out.holds) {
    std::string which, tilts;
    for (int k : left) {
      which += (which.empty() ? "" : ", ") + std::to_string(k);
      tilts += (tilts.empty() ? "" : ", ") + fixed(best_face_tilt_deg(detections[static_cast<std::size_t>(k)].pose));
    }
    out.why = "only detection(s) " + which + " stay, no face within the cup's tilt (best " + tilts + " deg, limit " +
              fixed(params.cup_max_tilt_deg) + "), untouched by the batch; " + out.why;
  }
  return out;
}

}  // namespace pelletcell::cell
