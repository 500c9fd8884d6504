#include "core/picking/pick_planner.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>

#include "core/common/error.h"
#include "core/geometry/cylinder_surface.h"
#include "core/detection/common/exposure.h"
#include "core/detection/common/height_grid.h"
#include "core/picking/contacts.h"

namespace pelletcell {
namespace {

using picking::sample_all;
using picking::surface_gap;
using picking::tool_gap;

double tilt_from_vertical_deg(const Eigen::Vector3d& n) {
  return std::acos(std::clamp(n.normalized().z(), -1.0, 1.0)) * 180.0 / 3.14159265358979323846;
}

struct Face {
  Eigen::Vector3d point, approach;
  bool on_cap;
  std::string problem;  // empty if the cup fits on this face
};

Face cap_face(const Cylinder& c, const PickParams& p) {
  Face f{c.center_mm + 0.5 * c.length_mm * c.axis, c.axis, true, ""};
  const double cup_r = 0.5 * p.cup_diameter_mm;
  if (cup_r > c.radius_mm - p.face_margin_mm) f.problem = "cup wider than the cap";
  return f;
}

Face mantle_face(const Cylinder& c, const PickParams& p) {
  const Eigen::Vector3d n = up_perpendicular(c.axis);
  Face f{c.center_mm + c.radius_mm * n, n, false, ""};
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

// Distance the tool path keeps from the bin walls (horizontal), up to the wall top.
double wall_gap(const Face& f, double tool_r, const PickParams& p) {
  const BinSpec& b = p.bin;
  if (!(b.x_min_mm < b.x_max_mm) || !(b.y_min_mm < b.y_max_mm)) return 1e9;
  const double top = b.floor_z_mm + (b.wall_height_mm > 0 ? b.wall_height_mm : 3 * p.pellet.length_mm);
  double gap = 1e9;
  for (double t = 0; t <= p.tool_length_mm; t += 1.0) {
    const Eigen::Vector3d q = f.point + t * f.approach;
    if (q.z() > top + 1) break;
    gap = std::min({gap, q.x() - b.x_min_mm, b.x_max_mm - q.x(), q.y() - b.y_min_mm, b.y_max_mm - q.y()});
  }
  return gap - tool_r;
}

// Why the pose is not known well enough for a sealed pick (empty if it is).
std::string pose_problem(const Detection& d, const PickParams& p) {
  std::ostringstream m;
  if (!d.axial_position_observed) {
    m << "position along the axis not in the data (+-" << std::lround(10 * d.axial_uncertainty_mm) / 10.0 << " mm)";
  } else if (d.axial_uncertainty_mm > p.max_axial_uncertainty_mm) {
    m << "position along the axis uncertain (+-" << std::lround(10 * d.axial_uncertainty_mm) / 10.0 << " mm)";
  } else if (d.fit_rms_mm > p.max_fit_rms_mm) {
    m << "weak fit (rms " << std::lround(1000 * d.fit_rms_mm) / 1000.0 << " mm)";
  }
  return m.str();
}

}  // namespace

PickParams pick_params_from_config(const CellConfig& config) {
  PickParams p;
  p.pellet = config.pellet;
  p.bin = config.bin;
  p.cup_diameter_mm = config.gripper.cup_diameter_mm;
  p.cup_max_tilt_deg = config.gripper.cup_max_tilt_deg;
  p.max_incidence_deg = config.scanner.max_incidence_deg;
  return p;
}

std::vector<double> exposed_fractions(const PointCloud& cloud, const std::vector<Detection>& detections,
                                      const PickParams& params) {
  HeightGridParams gp;
  gp.cell_mm = std::clamp(params.pellet.diameter_mm / 24.0, 0.25, 0.5);
  const HeightGrid grid(cloud, params.bin, gp);
  ExposureParams ep;
  ep.max_incidence_deg = params.max_incidence_deg;
  std::vector<double> out;
  for (const auto& d : detections) out.push_back(pellet_exposure(grid, d.pose, ep).fraction());
  return out;
}

PickPlan plan_picks(const std::vector<Detection>& detections, const std::vector<double>& exposed,
                    const PickParams& params) {
  if (exposed.size() != detections.size()) throw Error("plan_picks: one exposure per detection expected");
  if (!(params.cup_diameter_mm > 0)) throw Error("plan_picks: cup diameter must be positive");
  const int n = static_cast<int>(detections.size());
  std::vector<Cylinder> pellets;
  for (const auto& d : detections) pellets.push_back(d.pose);
  const auto samples = sample_all(pellets, 1.0);
  const double tool_r = std::max(0.5 * params.cup_diameter_mm, params.tool_radius_mm);

  // Which pellets touch, and which one lies on which.
  std::vector<std::vector<char>> touching(n, std::vector<char>(n, 0));
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) {
      const bool t = surface_gap(pellets[i], samples[i], pellets[j], samples[j]) < params.contact_tolerance_mm;
      touching[i][j] = touching[j][i] = t ? 1 : 0;
    }
  double pile_top = params.bin.floor_z_mm + 1;
  for (const auto& c : pellets) pile_top = std::max(pile_top, c.center_mm.z() + half_extents(c).z());

  PickPlan plan;
  plan.picks.resize(n);
  for (int i = 0; i < n; ++i) {
    PickCandidate& pick = plan.picks[i];
    const Cylinder& c = pellets[i];
    pick.exposed = exposed[i];
    std::vector<Face> faces;
    switch (detections[i].cls) {
      case PelletClass::standing: faces = {cap_face(c, params)}; break;
      case PelletClass::lying: faces = {mantle_face(c, params)}; break;
      case PelletClass::tilted: faces = {cap_face(c, params), mantle_face(c, params)}; break;
    }
    std::sort(faces.begin(), faces.end(), [](const Face& a, const Face& b) { return a.approach.z() > b.approach.z(); });
    std::string first_problem;
    double best_clearance = -1;
    const Face* chosen = nullptr;
    for (const Face& f : faces) {
      std::string problem = f.problem;
      double clearance = 1e9;
      if (problem.empty() && tilt_from_vertical_deg(f.approach) > params.cup_max_tilt_deg) {
        std::ostringstream m;
        m << "approach tilted " << std::lround(tilt_from_vertical_deg(f.approach)) << " deg (limit "
          << params.cup_max_tilt_deg << ")";
        problem = m.str();
      }
      if (problem.empty()) {
        const double wg = wall_gap(f, tool_r, params);
        clearance = wg;
        if (wg < params.clearance_mm) problem = "tool path too close to the bin wall";
      }
      for (int j = 0; j < n && problem.empty(); ++j) {
        if (j == i) continue;
        const double g = tool_gap(f.point, f.approach, params.tool_length_mm, tool_r, samples[j]);
        clearance = std::min(clearance, g);
        if (g < params.clearance_mm) problem = "tool path hits pellet " + std::to_string(j);
      }
      if (problem.empty()) {
        if (clearance > best_clearance) {
          best_clearance = clearance;
          chosen = &f;
        }
        break;  // faces are sorted by how upright the approach is: the first feasible one wins
      }
      if (first_problem.empty()) first_problem = problem;
    }
    const Face& shown = chosen ? *chosen : faces.front();
    pick.pick_point_mm = shown.point;
    pick.approach = shown.approach;
    pick.on_cap = shown.on_cap;
    for (int j = 0; j < n && first_problem.empty(); ++j) {
      if (j != i && touching[i][j] && pellets[j].center_mm.z() > c.center_mm.z() + 0.25 * c.radius_mm) {
        first_problem = "pellet " + std::to_string(j) + " lies on it";
      }
    }
    if (first_problem.empty() && chosen == nullptr) first_problem = "no feasible face";
    if (first_problem.empty()) first_problem = pose_problem(detections[i], params);
    if (first_problem.empty() && pick.exposed < params.min_exposed) {
      std::ostringstream m;
      m << "only " << std::lround(100 * pick.exposed) << " % exposed";
      first_problem = m.str();
    }
    pick.pickable = first_problem.empty();
    pick.reason = first_problem;
    const double height = std::clamp((pick.pick_point_mm.z() - params.bin.floor_z_mm) /
                                         std::max(1.0, pile_top - params.bin.floor_z_mm), 0.0, 1.0);
    const double clearance_factor = chosen ? std::clamp(best_clearance / 5.0, 0.2, 1.0) : 0.2;
    pick.score = std::clamp(pick.exposed, 0.0, 1.0) * (0.5 + 0.5 * height) * clearance_factor;
  }

  plan.order.resize(n);
  std::iota(plan.order.begin(), plan.order.end(), 0);
  std::stable_sort(plan.order.begin(), plan.order.end(), [&](int a, int b) {
    if (plan.picks[a].pickable != plan.picks[b].pickable) return plan.picks[a].pickable;
    return plan.picks[a].score > plan.picks[b].score;
  });

  // A later batch member may not touch an earlier one (picking it could move the later one) and
  // no earlier tool path may pass near it.
  for (int k : plan.order) {
    if (!plan.picks[k].pickable) break;
    bool ok = true;
    for (int m : plan.batch) {
      if (touching[k][m]) {
        ok = false;
        break;
      }
      const auto& pm = plan.picks[m];
      if (tool_gap(pm.pick_point_mm, pm.approach, params.tool_length_mm, tool_r, samples[k]) <
          params.batch_margin_mm) {
        ok = false;
        break;
      }
    }
    if (ok) plan.batch.push_back(k);
  }
  return plan;
}

}  // namespace pelletcell
