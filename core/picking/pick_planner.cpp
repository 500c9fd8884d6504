#include "core/picking/pick_planner.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <optional>
#include <sstream>

#include "core/common/error.h"
#include "core/detection/common/exposure.h"
#include "core/detection/common/height_grid.h"
#include "core/geometry/cylinder_surface.h"
#include "core/picking/contacts.h"

namespace pelletcell {
namespace {

using picking::sample_all;
using picking::surface_gap;
using picking::tool_gap;

// Neighbours this close to a tool path are remembered with their gap (the clearance score stops
// growing at 5 mm).
constexpr double kNearMm = 6.0;
// The cup rim keeps this far inside the stretch of mantle the data shows.
constexpr double kRunMarginMm = 0.5;
// A pellet rests on the floor by itself: lowest point this close to it, axis this close to level
// or upright (10x the detection's errors, far below the 12 mm a pellet beneath would lift it;
// the empty-bin proof's rule, docs/cell-controller.md).
constexpr double kRestToleranceMm = 1.0;
constexpr double kLevelToleranceDeg = 3.0;
// A lifted pellet may slide along a touching one (gap unchanged) but not press into it.
constexpr double kLiftCloserMm = 0.05;

double tilt_from_vertical_deg(const Eigen::Vector3d& n) {
  return std::acos(std::clamp(n.normalized().z(), -1.0, 1.0)) * 180.0 / 3.14159265358979323846;
}

struct Face {
  Eigen::Vector3d point, approach;
  bool on_cap;
  std::string problem;      // empty if the cup fits on this face
  double axial_slack = 0;   // the pellet may sit this far either way along its axis
  double turn_deg = 0;      // a mantle face turned about the axis from the top line
};

// Turned mantle faces: this step, and this far inside cup_max_tilt (the axis error is 0.01 deg,
// the margin keeps the seal off the tilt limit the cup was qualified at).
constexpr double kTurnStepDeg = 5;
constexpr double kTurnTiltMarginDeg = 2;

Face cap_face(const Cylinder& c, const PickParams& p) {
  Face f{c.center_mm + 0.5 * c.length_mm * c.axis, c.axis, true, "", 0};
  const double cup_r = 0.5 * p.cup_diameter_mm;
  if (cup_r > c.radius_mm - p.face_margin_mm) f.problem = "cup wider than the cap";
  return f;
}

Face mantle_face(const Cylinder& c, const PickParams& p, double turn_deg = 0) {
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

// A guessed pellet's cap is wherever its end really is: unknown. Its mantle face moves onto the
// observed stretch when the cup fits there, and then seals wherever the pellet is.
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

// Distance the tool path keeps from the bin walls (horizontal), up to the wall top. A turned face
// leans further: its path counts until the tool's rim (not its axis) is above the wall top.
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

// The space a detection may really take: a guessed one is lengthened by its slack both ways.
Cylinder possible_extent(const Detection& d, const PickParams& p) {
  Cylinder c = d.pose;
  if (axial_guessed(d, p)) {
    const double slack = has_run(d) ? slack_from_run(d) : d.axial_uncertainty_mm;
    c.length_mm += 2 * std::min(slack, c.length_mm);
  }
  return c;
}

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

// What is fixed about one face of one candidate; the neighbours are judged later, against the
// set of pellets already gone.
struct FaceEval {
  Face face;
  double wall_clearance = 1e9;
  std::vector<std::pair<int, double>> near;  // (pellet, tool gap) within kNearMm, by pellet index
  // Pellets the part would press into when lifted out along this face's approach (measured when
  // first needed: most faces are refused before).
  mutable std::optional<std::vector<int>> lift_hits;
};

struct Candidate {
  std::vector<FaceEval> faces;  // most upright approach first
  std::vector<int> lying_on;    // pellets touching it from above
  std::string fit_problem;
  double exposed = 0;                  // with every detection in place
  int expected_cells = 0, observed_cells = 0;
  std::vector<int> occluded_by;        // cells covered by each other detection (cloud planning only)
};

struct Outcome {
  PickCandidate pick;
  double clearance = 0;
};

class Planner {
 public:
  Planner(const std::vector<Detection>& detections, const PickParams& params)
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

  void set_exposure(int i, double fraction) { candidates_[i].exposed = fraction; }

  void measure_exposure(const PointCloud& cloud) {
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

  // The candidate judged with the pellets in `gone` already picked.
  Outcome judge(int i, const std::vector<char>& gone) const {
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

  // May `k` follow the earlier member `m` in one batch? Not if they touch (picking m could move
  // k) unless m lay on k and is lifted off it, nor if m's tool path passes near k. "": it may.
  std::string follow_problem(int k, int m, const PickCandidate& pick_m, bool sequential) const {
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
  bool may_follow(int k, int m, const PickCandidate& pick_m, bool sequential) const {
    return follow_problem(k, m, pick_m, sequential).empty();
  }

  int size() const { return n_; }

 private:
  void describe(int i) {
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
  const std::vector<int>& lift_hits(int i, const FaceEval& f) const {
    if (!f.lift_hits)
      f.lift_hits = picking::lift_hits(extents_, samples_, i, f.face.approach, params_.tool_length_mm,
                                       params_.clearance_mm, kLiftCloserMm);
    return *f.lift_hits;
  }

  // Whether pellet j's surface can come within kNearMm of the face's tool path: its samples lie
  // within the bounding sphere of its extent (a shortcut only; the gap is measured on the samples).
  bool within_reach(const Face& f, int j) const {
    const Cylinder& e = extents_[j];
    const double bound = std::hypot(e.radius_mm, 0.5 * e.length_mm);
    const double t = std::clamp((e.center_mm - f.point).dot(f.approach), 0.0, params_.tool_length_mm);
    return (e.center_mm - (f.point + t * f.approach)).norm() - bound - tool_r_ < kNearMm + 0.5;
  }

  // Which other detection's top surface the point measured above pellet i lies on (-1: none).
  int covering(int i, const Eigen::Vector3f& p) const {
    for (int j = 0; j < n_; ++j) {
      if (j == i) continue;
      const auto hit = top_hit(detections_[j].pose, p.x(), p.y());
      if (hit && std::abs(hit->z - p.z()) <= 1.0) return j;
    }
    return -1;
  }

  // Share of what the scanner could see of pellet i that the data shows, not counting the cells
  // covered by pellets since picked (unknown now, neither for nor against it).
  double exposed_after(int i, const std::vector<char>& gone) const {
    const Candidate& c = candidates_[i];
    if (c.occluded_by.empty()) return c.exposed;
    int expected = c.expected_cells;
    for (int j = 0; j < n_; ++j)
      if (gone[j]) expected -= c.occluded_by[j];
    return expected > 0 ? static_cast<double>(c.observed_cells) / expected : 0.0;
  }

  const std::vector<Detection>& detections_;
  const PickParams& params_;
  const int n_;
  double tool_r_ = 0;
  double pile_top_ = 0;
  std::vector<Cylinder> extents_;
  std::vector<char> rests_alone_;  // lies or stands on the floor by itself (kRestToleranceMm)
  std::vector<std::vector<Eigen::Vector3d>> samples_;
  std::vector<std::vector<char>> touching_;
  std::vector<Candidate> candidates_;
};

std::vector<int> pickable_first(const std::vector<PickCandidate>& picks) {
  std::vector<int> order(picks.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    if (picks[a].pickable != picks[b].pickable) return picks[a].pickable;
    return picks[a].score > picks[b].score;
  });
  return order;
}

// Every pellet judged with none gone; the batch: walk the order, take what may follow every
// earlier member.
PickPlan plan_free_batch(const Planner& planner) {
  const int n = planner.size();
  PickPlan plan;
  const std::vector<char> none(n, 0);
  for (int i = 0; i < n; ++i) plan.picks.push_back(planner.judge(i, none).pick);
  plan.order = pickable_first(plan.picks);
  for (int k : plan.order) {
    if (!plan.picks[k].pickable) break;
    const bool ok = std::all_of(plan.batch.begin(), plan.batch.end(),
                                [&](int m) { return planner.may_follow(k, m, plan.picks[m], false); });
    if (ok) plan.batch.push_back(k);
  }
  return plan;
}

// The batch grown one pick at a time: after each member is taken as gone, every other pellet is
// judged again and the best that may now be picked and may follow every member joins.
PickPlan plan_sequential_batch(const Planner& planner, const PickVeto& veto) {
  const int n = planner.size();
  PickPlan plan;
  std::vector<char> gone(n, 0), refused(n, 0);
  // The veto looks at the pick point and approach: asked again only when they changed.
  std::vector<std::optional<Eigen::Vector3d>> approved_at(n);
  for (int i = 0; i < n; ++i) plan.picks.push_back(planner.judge(i, gone).pick);
  while (true) {
    int best = -1;
    PickCandidate best_pick;
    for (int k = 0; k < n; ++k) {
      if (gone[k] || refused[k]) continue;
      PickCandidate pick = planner.judge(k, gone).pick;
      if (!pick.pickable || (best >= 0 && pick.score <= best_pick.score)) continue;
      const bool ok = std::all_of(plan.batch.begin(), plan.batch.end(),
                                  [&](int m) { return planner.may_follow(k, m, plan.picks[m], true); });
      if (!ok) continue;
      const bool approved = approved_at[k] && (*approved_at[k] - pick.pick_point_mm).norm() < 1e-9;
      if (veto && !approved) {
        if (std::string why = veto(k, pick); !why.empty()) {
          refused[k] = 1;
          plan.picks[k].pickable = false;
          plan.picks[k].reason = std::move(why);
          continue;
        }
        approved_at[k] = pick.pick_point_mm;
      }
      best = k;
      best_pick = std::move(pick);
    }
    if (best < 0) break;
    plan.picks[best] = std::move(best_pick);
    plan.batch.push_back(best);
    gone[best] = 1;
  }
  // A pellet refused with nothing gone was refused for the first check that failed then, which
  // may name a batch pellet ("tool path hits pellet 20" with 20 picked first): say what keeps it
  // once the batch is gone, the state the next scan will judge.
  for (int k = 0; k < n; ++k) {
    if (gone[k] || refused[k]) continue;
    PickCandidate& pick = plan.picks[k];
    if (!pick.pickable) {
      const PickCandidate now = planner.judge(k, gone).pick;
      if (!now.pickable) {
        pick.reason = now.reason;
        continue;
      }
    }
    for (int m : plan.batch) {
      if (std::string why = planner.follow_problem(k, m, plan.picks[m], true); !why.empty()) {
        (pick.pickable ? pick.waits : pick.reason) = (pick.pickable ? "" : "waits for a rescan: ") + why;
        break;
      }
    }
  }
  plan.order = pickable_first(plan.picks);
  return plan;
}

}  // namespace

std::vector<int> lift_hits(const std::vector<Detection>& detections, int index, const Eigen::Vector3d& approach,
                           const PickParams& params) {
  if (index < 0 || index >= static_cast<int>(detections.size())) throw Error("lift_hits: no such detection");
  std::vector<Cylinder> extents;
  for (const auto& d : detections) extents.push_back(possible_extent(d, params));
  return picking::lift_hits(extents, sample_all(extents, 1.0), index, approach, params.tool_length_mm,
                            params.clearance_mm, kLiftCloserMm);
}

PickParams pick_params_from_config(const CellConfig& config) {
  PickParams p;
  p.pellet = config.pellet;
  p.bin = config.bin;
  p.cup_diameter_mm = config.gripper.cup_diameter_mm;
  p.cup_max_tilt_deg = config.gripper.cup_max_tilt_deg;
  p.tool_radius_mm = config.gripper.tool_radius_mm;  // the same body the sim world collides with
  p.tool_length_mm = config.gripper.tool_length_mm;
  p.max_incidence_deg = config.scanner.max_incidence_deg;
  p.follow_touching_at_rest = true;
  p.mantle_turn_max_deg = config.picking.turned_in_plan ? 60 : 0;
  return p;
}

std::vector<double> exposed_fractions(const PointCloud& cloud, const std::vector<Detection>& detections,
                                      const PickParams& params) {
  const HeightGrid grid = exposure_grid(cloud, params);
  const ExposureParams ep = exposure_params(params);
  std::vector<double> out;
  for (const auto& d : detections) out.push_back(pellet_exposure(grid, d.pose, ep).fraction());
  return out;
}

PickPlan plan_picks(const std::vector<Detection>& detections, const std::vector<double>& exposed,
                    const PickParams& params) {
  if (exposed.size() != detections.size()) throw Error("plan_picks: one exposure per detection expected");
  Planner planner(detections, params);
  for (int i = 0; i < planner.size(); ++i) planner.set_exposure(i, exposed[static_cast<std::size_t>(i)]);
  return plan_free_batch(planner);
}

PickPlan plan_picks(const PointCloud& cloud, const std::vector<Detection>& detections, const PickParams& params,
                    const PickVeto& veto) {
  Planner planner(detections, params);
  planner.measure_exposure(cloud);
  return plan_sequential_batch(planner, veto);
}

}  // namespace pelletcell
