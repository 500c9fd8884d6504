#include "core/detection/model/proposals.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <unordered_set>

#include "core/geometry/cylinder_surface.h"

namespace pelletcell::model {
namespace {

constexpr double kPiHere = std::numbers::pi;

Cylinder make_cylinder(const Eigen::Vector3d& center, const Eigen::Vector3d& axis, const ModelParams& p) {
  Cylinder c;
  c.center_mm = center;
  c.axis = canonical_axis(axis);
  c.radius_mm = p.radius_mm;
  c.length_mm = p.length_mm;
  return c;
}

// Fixed-radius circle centre by Gauss-Newton on |q - c| - R.
Eigen::Vector2d fit_circle_fixed_radius(const std::vector<Eigen::Vector2d>& q, Eigen::Vector2d c,
                                        double R, double gate) {
  for (int it = 0; it < 10; ++it) {
    Eigen::Matrix2d H = Eigen::Matrix2d::Zero();
    Eigen::Vector2d g = Eigen::Vector2d::Zero();
    int used = 0;
    for (const auto& p : q) {
      const Eigen::Vector2d d = p - c;
      const double r = d.norm();
      if (r < 1e-9) continue;
      const double res = r - R;
      if (std::abs(res) > gate) continue;
      const Eigen::Vector2d J = -d / r;
      H += J * J.transpose();
      g += J * res;
      ++used;
    }
    if (used < 3) break;
    const Eigen::Vector2d step = -(H + 1e-9 * Eigen::Matrix2d::Identity()).ldlt().solve(g);
    c += step;
    if (step.norm() < 1e-5) break;
  }
  return c;
}

}  // namespace

std::vector<Cylinder> propose_from_cap(const HeightGrid& grid, const Region& region,
                                       const ModelParams& params) {
  const double R = params.radius_mm, cell = grid.cell_mm();
  // Plane of the patch.
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (int i : region.cells) mean += grid.point(i).cast<double>();
  mean /= static_cast<double>(region.cells.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (int i : region.cells) {
    const Eigen::Vector3d d = grid.point(i).cast<double>() - mean;
    cov += d * d.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
  es.computeDirect(cov);
  Eigen::Vector3d n = es.eigenvectors().col(0);
  if (n.z() < 0) n = -n;
  Eigen::Vector3d u, v;
  orthonormal_basis(n, u, v);

  // Boundary cells of the patch, in plane coordinates.
  std::unordered_set<int> members(region.cells.begin(), region.cells.end());
  std::vector<Eigen::Vector2d> boundary, inside;
  for (int i : region.cells) {
    const Eigen::Vector3d d = grid.point(i).cast<double>() - mean;
    const Eigen::Vector2d q(d.dot(u), d.dot(v));
    inside.push_back(q);
    const int ix = grid.ix_of(i), iy = grid.iy_of(i);
    bool edge = false;
    for (int k = 0; k < 4 && !edge; ++k) {
      const int jx = ix + (k == 0) - (k == 1), jy = iy + (k == 2) - (k == 3);
      edge = !grid.inside(jx, jy) || !members.count(grid.index(jx, jy));
    }
    if (edge) boundary.push_back(q);
  }
  if (boundary.size() < 8) return {};

  // Hough accumulator over candidate centres.
  Eigen::Vector2d lo = inside.front(), hi = inside.front();
  for (const auto& q : inside) lo = lo.cwiseMin(q), hi = hi.cwiseMax(q);
  lo.array() -= R;
  hi.array() += R;
  const double bin = cell;
  const int ax = static_cast<int>(std::ceil((hi.x() - lo.x()) / bin)) + 1;
  const int ay = static_cast<int>(std::ceil((hi.y() - lo.y()) / bin)) + 1;
  std::vector<float> acc(static_cast<std::size_t>(ax * ay), 0.0f);
  const int n_votes = static_cast<int>(std::ceil(2 * kPiHere * R / (0.5 * bin)));
  for (const auto& q : boundary) {
    for (int k = 0; k < n_votes; ++k) {
      const double phi = 2 * kPiHere * k / n_votes;
      const double cx = q.x() + R * std::cos(phi), cy = q.y() + R * std::sin(phi);
      const int bx = static_cast<int>((cx - lo.x()) / bin), by = static_cast<int>((cy - lo.y()) / bin);
      if (bx < 0 || by < 0 || bx >= ax || by >= ay) continue;
      acc[static_cast<std::size_t>(by * ax + bx)] += 1.0f;
    }
  }
  // Smooth 3x3 so that a peak split over neighbouring bins still counts fully.
  std::vector<float> smooth(acc.size(), 0.0f);
  for (int y = 1; y + 1 < ay; ++y)
    for (int x = 1; x + 1 < ax; ++x) {
      float s = 0;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) s += acc[static_cast<std::size_t>((y + dy) * ax + x + dx)];
      smooth[static_cast<std::size_t>(y * ax + x)] = s;
    }
  const double full_circle_cells = 2 * kPiHere * R / cell;
  // Each boundary point puts ~n_votes/(2 pi R / bin) = 2 votes per bin on its circle; smoothed
  // over 3x3 a true centre collects about 3 votes per boundary cell on the rim.
  const float min_votes = static_cast<float>(0.3 * full_circle_cells * 3.0);

  std::vector<Cylinder> out;
  for (int found = 0; found < 6; ++found) {
    const auto best = std::max_element(smooth.begin(), smooth.end());
    if (*best < min_votes) break;
    const int b = static_cast<int>(best - smooth.begin());
    Eigen::Vector2d c(lo.x() + (b % ax + 0.5) * bin, lo.y() + (b / ax + 0.5) * bin);
    // Suppress this peak's neighbourhood for the next disc.
    for (int y = 0; y < ay; ++y)
      for (int x = 0; x < ax; ++x) {
        const Eigen::Vector2d q(lo.x() + (x + 0.5) * bin, lo.y() + (y + 0.5) * bin);
        if ((q - c).norm() < R) smooth[static_cast<std::size_t>(y * ax + x)] = 0;
      }
    // The disc must be mostly patch (or it is a ghost made of several discs' edges).
    int in_disc = 0;
    for (const auto& q : inside) in_disc += (q - c).norm() < R - cell ? 1 : 0;
    const double disc_cells = kPiHere * (R - cell) * (R - cell) / (cell * cell);
    if (in_disc < 0.3 * disc_cells) continue;
    c = fit_circle_fixed_radius(boundary, c, R, 2.0 * cell);
    c = fit_circle_fixed_radius(boundary, c, R, 1.0 * cell);
    const Eigen::Vector3d cap_center = mean + c.x() * u + c.y() * v;
    out.push_back(make_cylinder(cap_center - 0.5 * params.length_mm * n, n, params));
  }
  return out;
}

namespace {

// One smooth patch of one mantle (empty if the cells are not on one cylinder of this radius).
std::vector<Cylinder> propose_from_mantle_cells(const HeightGrid& grid, const std::vector<CellNormal>& normals,
                                                const std::vector<int>& cells, const ModelParams& params) {
  const double R = params.radius_mm, L = params.length_mm;
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (int i : cells) {
    const Eigen::Vector3d nn = normals[i].normal.cast<double>();
    scatter += nn * nn.transpose();
    mean += grid.point(i).cast<double>();
  }
  mean /= static_cast<double>(cells.size());
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
  es.computeDirect(scatter / static_cast<double>(cells.size()));
  Eigen::Vector3d axis = es.eigenvectors().col(0);
  if (es.eigenvalues()(1) < 0.01) {
    // Normals nearly all alike (a narrow strip): the axis runs along the strip instead.
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (int i : cells) {
      const Eigen::Vector3d d = grid.point(i).cast<double>() - mean;
      cov += d * d.transpose();
    }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> pts;
    pts.computeDirect(cov);
    axis = pts.eigenvectors().col(2);
  }
  axis.normalize();
  Eigen::Vector3d u, v;
  orthonormal_basis(axis, u, v);
  std::vector<Eigen::Vector2d> q;
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  double tmin = 1e300, tmax = -1e300;
  for (int i : cells) {
    const Eigen::Vector3d d = grid.point(i).cast<double>() - mean;
    const Eigen::Vector3d nn = normals[i].normal.cast<double>();
    Eigen::Vector2d m(nn.dot(u), nn.dot(v));
    if (m.norm() < 1e-6) continue;
    m.normalize();
    q.emplace_back(d.dot(u), d.dot(v));
    c += q.back() - R * m;
    const double t = d.dot(axis);
    tmin = std::min(tmin, t);
    tmax = std::max(tmax, t);
  }
  if (q.size() < 6) return {};
  c /= static_cast<double>(q.size());
  c = fit_circle_fixed_radius(q, c, R, 1.5);
  c = fit_circle_fixed_radius(q, c, R, 0.5);
  double sq = 0;
  for (const auto& p : q) sq += std::pow((p - c).norm() - R, 2);
  if (std::sqrt(sq / static_cast<double>(q.size())) > 0.5) return {};  // not a mantle of this radius

  const Eigen::Vector3d line_point = mean + c.x() * u + c.y() * v;
  std::vector<double> positions;
  const double extent = tmax - tmin;
  if (extent > 1.4 * L) {  // pellets end to end share one smooth mantle
    const int k = static_cast<int>(std::round(extent / L));
    for (int j = 0; j < k; ++j) positions.push_back(tmin + 0.5 * L + (extent - L) * j / std::max(1, k - 1));
  } else {
    positions.push_back(0.5 * (tmin + tmax));
  }
  std::vector<Cylinder> out;
  for (double t : positions) out.push_back(make_cylinder(line_point + t * axis, axis, params));
  return out;
}

}  // namespace

std::vector<Cylinder> propose_from_mantle(const HeightGrid& grid, const std::vector<CellNormal>& normals,
                                          const Region& region, const ModelParams& params) {
  std::vector<Cylinder> out = propose_from_mantle_cells(grid, normals, region.cells, params);
  // A smooth patch over several pellets (lying side by side at a shallow crease, end to end at an
  // angle, one on another) is not one cylinder: propose from pieces of it instead, discs of one
  // radius around seeds a radius apart, each small enough to lie mostly on one pellet.
  const double cell = grid.cell_mm(), R = params.radius_mm;
  const double one_mantle_cells = 0.9 * 2 * R * params.length_mm / (cell * cell);
  if (!out.empty() && static_cast<double>(region.cells.size()) < 1.3 * one_mantle_cells) return out;
  const int step = std::max(1, static_cast<int>(std::lround(R / cell)));
  const int reach = static_cast<int>(std::ceil(R / cell));
  std::unordered_set<int> members(region.cells.begin(), region.cells.end());
  std::vector<int> piece;
  for (int seed : region.cells) {
    const int sx = grid.ix_of(seed), sy = grid.iy_of(seed);
    if (sx % step != 0 || sy % step != 0) continue;
    piece.clear();
    for (int dy = -reach; dy <= reach; ++dy)
      for (int dx = -reach; dx <= reach; ++dx) {
        if (dx * dx + dy * dy > reach * reach || !grid.inside(sx + dx, sy + dy)) continue;
        const int i = grid.index(sx + dx, sy + dy);
        if (members.count(i)) piece.push_back(i);
      }
    if (piece.size() < 0.5 * 3.14159 * reach * reach) continue;
    for (const Cylinder& c : propose_from_mantle_cells(grid, normals, piece, params)) {
      const bool known = std::any_of(out.begin(), out.end(), [&](const Cylinder& o) {
        return (o.center_mm - c.center_mm).norm() < 0.5 * R && axis_angle_deg(o.axis, c.axis) < 10;
      });
      if (!known) out.push_back(c);
    }
  }
  return out;
}

}  // namespace pelletcell::model
