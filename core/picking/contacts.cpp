#include "core/picking/contacts.h"

#include <algorithm>
#include <cmath>

#include "core/geometry/cylinder_surface.h"

namespace pelletcell::picking {

std::vector<std::vector<Eigen::Vector3d>> sample_all(const std::vector<Cylinder>& pellets, double spacing_mm) {
  std::vector<std::vector<Eigen::Vector3d>> out;
  out.reserve(pellets.size());
  for (const auto& c : pellets) out.push_back(sample_surface(c, spacing_mm));
  return out;
}

double surface_gap(const Cylinder& a, const std::vector<Eigen::Vector3d>& a_samples, const Cylinder& b,
                   const std::vector<Eigen::Vector3d>& b_samples) {
  const double reach = std::hypot(a.radius_mm, 0.5 * a.length_mm) + std::hypot(b.radius_mm, 0.5 * b.length_mm);
  const double centre_distance = (a.center_mm - b.center_mm).norm();
  if (centre_distance > reach + 10) return centre_distance - reach;
  double gap = 1e300;
  for (const auto& p : a_samples) gap = std::min(gap, surface_distance(b, p));
  for (const auto& p : b_samples) gap = std::min(gap, surface_distance(a, p));
  return gap;
}

double tool_gap(const Eigen::Vector3d& p, const Eigen::Vector3d& approach, double length, double radius,
                const std::vector<Eigen::Vector3d>& samples) {
  double gap = 1e300;
  for (const auto& q : samples) {
    const double t = std::clamp((q - p).dot(approach), 0.0, length);
    gap = std::min(gap, (q - (p + t * approach)).norm() - radius);
  }
  return gap;
}

std::vector<int> lift_hits(const std::vector<Cylinder>& pellets, const std::vector<std::vector<Eigen::Vector3d>>& samples,
                           int index, const Eigen::Vector3d& approach, double length, double clearance,
                           double tolerance) {
  std::vector<int> hits;
  const Eigen::Vector3d a = approach.normalized();
  const Cylinder& part = pellets[static_cast<std::size_t>(index)];
  const auto& part_samples = samples[static_cast<std::size_t>(index)];
  const double bound = std::hypot(part.radius_mm, 0.5 * part.length_mm);
  for (std::size_t j = 0; j < pellets.size(); ++j) {
    if (static_cast<int>(j) == index) continue;
    const Cylinder& other = pellets[j];
    const double reach = bound + std::hypot(other.radius_mm, 0.5 * other.length_mm) + clearance;
    // Both ways: a rim corner pokes between the other's samples.
    auto gap_at = [&](double s) {
      Cylinder moved = part;
      moved.center_mm += s * a;
      double gap = 1e300;
      for (const auto& q : samples[j]) gap = std::min(gap, surface_distance(moved, q));
      for (const auto& p : part_samples) gap = std::min(gap, surface_distance(other, p + s * a));
      return gap;
    };
    double allowed = clearance - tolerance;  // apart beyond reach: the gap exceeds the clearance
    for (double s = 0; s <= length; s += 0.5) {
      if ((part.center_mm + s * a - other.center_mm).norm() > reach) continue;
      const double g = gap_at(s);
      if (s == 0) {
        allowed = std::min(g, clearance) - tolerance;
      } else if (g < allowed) {
        hits.push_back(static_cast<int>(j));
        break;
      }
    }
  }
  return hits;
}

}  // namespace pelletcell::picking
