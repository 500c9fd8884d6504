// Pick candidates among their neighbours (candidates.h), with the two public pieces that share
// its rules: lift_hits and exposed_fractions (pick_planner.h).
#include "core/picking/candidates.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/common/error.h"
#include "core/detection/common/exposure.h"
#include "core/detection/common/height_grid.h"
#include "core/geometry/cylinder_surface.h"
#include "core/picking/contacts.h"

namespace pelletcell {
namespace picking {
namespace {

// Neighbours this close to a tool path are remembered with their gap (the clearance score stops
// growing at 5 mm).
constexpr double kNearMm = 6.0;
// A pellet rests on the floor by itself: lowest point this close to it, axis this close to level
// or upright (10x the detection's errors, far below the 12 mm a pellet beneath would lift it;
// the empty-bin proof's rule, docs/cell-controller.md).
constexpr double kRestToleranceMm = 1.0;
constexpr double kLevelToleranceDeg = 3.0;
// A lifted pellet may slide along a touching one (gap unchanged) but not press into it.
constexpr double kLiftCloserMm = 0.05;

// Turned mantle faces: this step, and this far inside cup_max_tilt (the axis error is 0.01 deg,
// the margin keeps the seal off the tilt limit the cup was qualified at).
constexpr double kTurnStepDeg = 5;
constexpr double kTurnTiltMarginDeg = 2;

// The grid and matching rules exposure is measured with (one cell ~1/24 of a pellet diameter).
HeightGrid exposure_grid(const PointCloud& cloud, const PickParams& p) {
  HeightGridParams gp;
  gp.cell_mm = std::clamp(p.pellet.diameter_mm / 24.0, 0.25, 0.5);
  return HeightGrid(cloud, p.bin, gp);
}

ExposureParams exposure_params(const PickParams& p) {
  ExposureParams ep;
  ep.max_incidence_deg = p.max_incidence_deg;
  return ep;
}

}  // namespace

Planner::Planner(const std::vector<Detection>& detections, const PickParams& params)
    : detections_(detections), params_(params), n_(static_cast<int>(detections.size())) {
  if (!(params.cup_diameter_mm > 0)) throw Error("plan_picks: cup diameter must be positive");
  tool_r_ = std::max(0.5 * params.cup_diameter_mm, params.tool_radius_mm);
  for (const auto& d : detections) extents_.push_back(possible_extent(d, params));
  samples_ = sample_all(extents_, 1.0);
  touching_.assign(n_, std::vector<char>(n_, 0));
  for (int i = 0; i < n_; ++i)
    for (int j = i + 1; j < n_; ++j) {
      const bool t = surface_gap(extents_[i], samples_[i], extents_[j], samples_[j]) < params.contact_tolerance_mm;
      touching_[i][j] = touching_[j][i] = t ? 1 : 0;
    }
  for (const auto& d : detections) {
    const double tilt = tilt_deg(d.pose.axis);
    rests_alone_.push_back(std::abs(lowest_z(d.pose) - params.bin.floor_z_mm) <= kRestToleranceMm &&
                           std::min(tilt, std::abs(90.0 - tilt)) <= kLevelToleranceDeg);
  }
  pile_top_ = params.bin.floor_z_mm + 1;
  for (const auto& d : detections) pile_top_ = std::max(pile_top_, d.pose.center_mm.z() + half_extents(d.pose).z());
  candidates_.resize(n_);
  for (int i = 0; i < n_; ++i) describe(i);
}

void Planner::measure_exposure(const PointCloud& cloud) {
  const HeightGrid grid = exposure_grid(cloud, params_);
  const ExposureParams ep = exposure_params(params_);
  for (int i = 0; i < n_; ++i) {
    Candidate& c = candidates_[i];
    c.occluded_by.assign(n_, 0);
    const Exposure e = pellet_exposure(grid, detections_[i].pose, ep, [&](const Eigen::Vector3f& p) {
      if (const int j = covering(i, p); j >= 0) ++c.occluded_by[j];
    });
    c.exposed = e.fraction();
    c.expected_cells = e.expected_cells;
    c.observed_cells = e.observed_cells;
  }
}

Outcome Planner::judge(int i, const std::vector<char>& gone) const {
  const Candidate& c = candidates_[i];
  Outcome out;
  PickCandidate& pick = out.pick;
  std::string problem;
  const FaceEval* chosen = nullptr;
  double clearance = -1;
  std::vector<int> after;
  for (const FaceEval& f : c.faces) {
    std::string face_problem = f.face.problem;
    double face_clearance = f.wall_clearance;
    std::vector<int> face_after;
    for (const auto& [j, gap] : f.near) {
      if (!face_problem.empty()) break;
      if (gone[j]) {
        if (gap < params_.clearance_mm) face_after.push_back(j);
        continue;
      }
      face_clearance = std::min(face_clearance, gap);
      if (gap < params_.clearance_mm) face_problem = "tool path hits pellet " + std::to_string(j);
    }
    if (face_problem.empty()) {
      for (int j : lift_hits(i, f)) {
        if (std::find(c.lying_on.begin(), c.lying_on.end(), j) != c.lying_on.end()) continue;  // below
        if (gone[j]) {
          face_after.push_back(j);
        } else {
          face_problem = "lifted out it would press into pellet " + std::to_string(j);
          break;
        }
      }
    }
    if (face_problem.empty()) {
      chosen = &f;
      clearance = face_clearance;
      after = std::move(face_after);
      break;  // faces are sorted by how upright the approach is: the first feasible one wins
    }
    if (problem.empty()) problem = face_problem;
  }
  const FaceEval& shown = chosen ? *chosen : c.faces.front();
  pick.pick_point_mm = shown.face.point;
  pick.approach = shown.face.approach;
  pick.on_cap = shown.face.on_cap;
  pick.axial_slack_mm = shown.face.axial_slack;
  pick.turn_deg = shown.face.turn_deg;
  if (chosen) problem.clear();
  for (int j : c.lying_on) {
    if (!problem.empty()) break;
    if (gone[j]) after.push_back(j);
    else problem = "pellet " + std::to_string(j) + " lies on it";
  }
  if (problem.empty()) problem = c.fit_problem;
  pick.exposed = exposed_after(i, gone);
  if (problem.empty() && pick.exposed < params_.min_exposed) {
    std::ostringstream m;
    m << "only " << std::lround(100 * pick.exposed) << " % exposed";
    problem = m.str();
  }
  pick.pickable = problem.empty();
  pick.reason = problem;
  std::sort(after.begin(), after.end());
  after.erase(std::unique(after.begin(), after.end()), after.end());
  pick.after = pick.pickable ? after : std::vector<int>{};
  const double height = std::clamp((pick.pick_point_mm.z() - params_.bin.floor_z_mm) /
                                       std::max(1.0, pile_top_ - params_.bin.floor_z_mm), 0.0, 1.0);
  const double clearance_factor = chosen ? std::clamp(clearance / 5.0, 0.2, 1.0) : 0.2;
  pick.score = std::clamp(pick.exposed, 0.0, 1.0) * (0.5 + 0.5 * height) * clearance_factor;
  out.clearance = clearance;
  return out;
}

std::string Planner::follow_problem(int k, int m, const PickCandidate& pick_m, bool sequential) const {
  if (touching_[k][m]) {
    const auto& on_k = candidates_[k].lying_on;
    const bool lifted_off = sequential && std::find(on_k.begin(), on_k.end(), m) != on_k.end();
    // m's lift was checked against k when m joined (lift_hits): it cannot press into k.
    const bool stays = sequential && params_.follow_touching_at_rest && rests_alone_[k];
    if (!lifted_off && !stays) return "touches batch pellet " + std::to_string(m);
  }
  if (tool_gap(pick_m.pick_point_mm, pick_m.approach, params_.tool_length_mm, tool_r_, samples_[k]) <
      params_.batch_margin_mm) {
    std::ostringstream why;
    why << "within " << params_.batch_margin_mm << " mm of batch pellet " << m << "'s tool path";
    return why.str();
  }
  return {};
}

void Planner::describe(int i) {
  const Detection& d = detections_[i];
  Candidate& c = candidates_[i];
  std::vector<Face> faces;
  switch (d.cls) {
    case PelletClass::standing: faces = {cap_face(d.pose, params_)}; break;
    case PelletClass::lying: faces = {mantle_face(d.pose, params_)}; break;
    case PelletClass::tilted: faces = {cap_face(d.pose, params_), mantle_face(d.pose, params_)}; break;
  }
  c.fit_problem = fit_problem(d, params_);
  if (d.cls != PelletClass::standing && !axial_guessed(d, params_) && c.fit_problem.empty()) {
    const double max_tilt = params_.cup_max_tilt_deg - kTurnTiltMarginDeg;
    for (double turn = kTurnStepDeg; turn <= params_.mantle_turn_max_deg + 1e-9; turn += kTurnStepDeg) {
      for (double sign : {1.0, -1.0}) {
        Face f = mantle_face(d.pose, params_, sign * turn);
        if (tilt_from_vertical_deg(f.approach) <= max_tilt) faces.push_back(std::move(f));
      }
    }
  }
  // Most upright first; turned faces after the top line they turn from.
  std::stable_sort(faces.begin(), faces.end(),
                   [](const Face& a, const Face& b) { return a.approach.z() > b.approach.z() + 1e-12; });
  for (Face& f : faces) {
    if (f.problem.empty() && tilt_from_vertical_deg(f.approach) > params_.cup_max_tilt_deg) {
      std::ostringstream m;
      m << "approach tilted " << std::lround(tilt_from_vertical_deg(f.approach)) << " deg (limit "
        << params_.cup_max_tilt_deg << ")";
      f.problem = m.str();
    }
    if (axial_guessed(d, params_)) place_on_observed_run(f, d, params_);
    FaceEval fe;
    if (f.problem.empty()) {
      fe.wall_clearance = wall_gap(f, tool_r_, params_);
      if (fe.wall_clearance < params_.clearance_mm) f.problem = "tool path too close to the bin wall";
    }
    if (f.problem.empty()) {
      for (int j = 0; j < n_; ++j) {
        if (j == i || !within_reach(f, j)) continue;
        const double g = tool_gap(f.point, f.approach, params_.tool_length_mm, tool_r_, samples_[j]);
        if (g < kNearMm) fe.near.emplace_back(j, g);
      }
    }
    fe.face = std::move(f);
    c.faces.push_back(std::move(fe));
  }
  for (int j = 0; j < n_; ++j) {
    if (j == i || !touching_[i][j]) continue;
    // A pellet resting on the floor by itself leans on nothing, whatever its centre's height (a
    // standing one beside a lying one is 2 mm higher).
    if (params_.follow_touching_at_rest && rests_alone_[j]) continue;
    if (extents_[j].center_mm.z() > extents_[i].center_mm.z() + 0.25 * extents_[i].radius_mm) c.lying_on.push_back(j);
  }
}

// What carrying pellet i out along the face's approach would press into (contacts.h): the world
// pushes what the part meets.
const std::vector<int>& Planner::lift_hits(int i, const FaceEval& f) const {
  if (!f.lift_hits)
    f.lift_hits = picking::lift_hits(extents_, samples_, i, f.face.approach, params_.tool_length_mm,
                                     params_.clearance_mm, kLiftCloserMm);
  return *f.lift_hits;
}

// Whether pellet j's surface can come within kNearMm of the face's tool path: its samples lie
// within the bounding sphere of its extent (a shortcut only; the gap is measured on the samples).
bool Planner::within_reach(const Face& f, int j) const {
  const Cylinder& e = extents_[j];
  const double bound = std::hypot(e.radius_mm, 0.5 * e.length_mm);
  const double t = std::clamp((e.center_mm - f.point).dot(f.approach), 0.0, params_.tool_length_mm);
  return (e.center_mm - (f.point + t * f.approach)).norm() - bound - tool_r_ < kNearMm + 0.5;
}

// Which other detection's top surface the point measured above pellet i lies on (-1: none).
int Planner::covering(int i, const Eigen::Vector3f& p) const {
  for (int j = 0; j < n_; ++j) {
    if (j == i) continue;
    const auto hit = top_hit(detections_[j].pose, p.x(), p.y());
    if (hit && std::abs(hit->z - p.z()) <= 1.0) return j;
  }
  return -1;
}

// Share of what the scanner could see of pellet i that the data shows, not counting the cells
// covered by pellets since picked (unknown now, neither for nor against it).
double Planner::exposed_after(int i, const std::vector<char>& gone) const {
  const Candidate& c = candidates_[i];
  if (c.occluded_by.empty()) return c.exposed;
  int expected = c.expected_cells;
  for (int j = 0; j < n_; ++j)
    if (gone[j]) expected -= c.occluded_by[j];
  return expected > 0 ? static_cast<double>(c.observed_cells) / expected : 0.0;
}

}  // namespace picking

std::vector<int> lift_hits(const std::vector<Detection>& detections, int index, const Eigen::Vector3d& approach,
                           const PickParams& params) {
  if (index < 0 || index >= static_cast<int>(detections.size())) throw Error("lift_hits: no such detection");
  std::vector<Cylinder> extents;
  for (const auto& d : detections) extents.push_back(picking::possible_extent(d, params));
  return picking::lift_hits(extents, picking::sample_all(extents, 1.0), index, approach, params.tool_length_mm,
                            params.clearance_mm, picking::kLiftCloserMm);
}

std::vector<double> exposed_fractions(const PointCloud& cloud, const std::vector<Detection>& detections,
                                      const PickParams& params) {
  const HeightGrid grid = picking::exposure_grid(cloud, params);
  const ExposureParams ep = picking::exposure_params(params);
  std::vector<double> out;
  for (const auto& d : detections) out.push_back(pellet_exposure(grid, d.pose, ep).fraction());
  return out;
}

}  // namespace pelletcell
