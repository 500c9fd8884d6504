// Per-pixel ray casting with one culling step: each solid's bounding box is projected once, and
// a pixel tests only the solids whose projected box covers its 16 x 16 tile. trace() tests every
// solid, so the tests can hold the culled render() against it.
#include "sim_hal/camera/camera_renderer.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/common/error.h"
#include "core/geometry/kuka.h"
#include "sim_hal/scanner/ray_cast.h"

namespace pelletcell::sim {
namespace {

constexpr int kTile = 16;
constexpr double kToolLengthMm = 120;
constexpr double kParallelEps = 1e-12;

struct Solid {
  const Cylinder* cylinder;
  CameraSurface surface;
  int index;
};

void check_solid(const Cylinder& c) {
  if (!c.center_mm.allFinite() || !c.axis.allFinite() || c.axis.norm() < 1e-9 || !(c.radius_mm > 0) ||
      !(c.length_mm > 0)) {
    throw GeometryError("camera: degenerate cylinder (centre, axis, radius or length)");
  }
}

std::vector<Solid> solids_of(const CameraScene& scene) {
  std::vector<Solid> out;
  for (std::size_t i = 0; i < scene.world.pellets.size(); ++i) {
    check_solid(scene.world.pellets[i]);
    out.push_back({&scene.world.pellets[i], CameraSurface::pellet, static_cast<int>(i)});
  }
  for (std::size_t i = 0; i < scene.tool.size(); ++i) {
    check_solid(scene.tool[i]);
    out.push_back({&scene.tool[i], CameraSurface::tool, static_cast<int>(i)});
  }
  return out;
}

// First hit of the bin (floor plane, the four thin walls of the inner box) before t_max.
PixelHit hit_bin(const BinSpec& bin, const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  PixelHit best;
  double best_t = std::numeric_limits<double>::infinity();
  if (d.z() < -kParallelEps) {
    const double t = (bin.floor_z_mm - o.z()) / d.z();
    if (t > 0) {
      best = {CameraSurface::floor, -1, t, -d.z(), o + t * d};
      best_t = t;
    }
  }
  const double z_top = bin.floor_z_mm + bin.wall_height_mm;
  const auto wall = [&](int axis, double at, int along, double lo, double hi) {
    if (std::abs(d[axis]) < kParallelEps) return;
    const double t = (at - o[axis]) / d[axis];
    if (t <= 0 || t >= best_t) return;
    const Eigen::Vector3d p = o + t * d;
    if (p[along] < lo || p[along] > hi || p.z() < bin.floor_z_mm || p.z() > z_top) return;
    best = {CameraSurface::wall, -1, t, std::abs(d[axis]), p};
    best_t = t;
  };
  wall(0, bin.x_min_mm, 1, bin.y_min_mm, bin.y_max_mm);
  wall(0, bin.x_max_mm, 1, bin.y_min_mm, bin.y_max_mm);
  wall(1, bin.y_min_mm, 0, bin.x_min_mm, bin.x_max_mm);
  wall(1, bin.y_max_mm, 0, bin.x_min_mm, bin.x_max_mm);
  return best;
}

PixelHit first_hit(const BinSpec& bin, const std::vector<const Solid*>& candidates, const Eigen::Vector3d& o,
                   const Eigen::Vector3d& d) {
  PixelHit best = hit_bin(bin, o, d);
  double t_max = best.surface == CameraSurface::none ? std::numeric_limits<double>::infinity() : best.range_mm;
  for (const Solid* solid : candidates) {
    const auto hit = raycast::intersect_cylinder(*solid->cylinder, o, d, 0, t_max);
    if (!hit) continue;
    t_max = hit->t;
    best = {solid->surface, solid->index, hit->t, std::max(0.0, -hit->normal.dot(d)), o + hit->t * d};
  }
  return best;
}

// Projected bounding box of a solid in pixels; the whole image when a corner is behind the camera.
struct PixelBox {
  int u0, v0, u1, v1;
};
PixelBox project_bounds(const CameraModel& m, const Cylinder& c) {
  const Eigen::Vector3d a = c.axis.normalized();
  Eigen::Vector3d half;
  for (int i = 0; i < 3; ++i) half[i] = std::abs(a[i]) * c.length_mm / 2 + c.radius_mm * std::sqrt(std::max(0.0, 1 - a[i] * a[i]));
  half.array() += 1e-3;  // a ray grazing the box edge still finds the solid
  double u_lo = std::numeric_limits<double>::infinity(), v_lo = u_lo, u_hi = -u_lo, v_hi = -u_lo;
  for (int corner = 0; corner < 8; ++corner) {
    const Eigen::Vector3d p = c.center_mm + Eigen::Vector3d(corner & 1 ? half.x() : -half.x(),
                                                            corner & 2 ? half.y() : -half.y(),
                                                            corner & 4 ? half.z() : -half.z());
    const auto uv = project(m, p);
    if (!uv) return {0, 0, m.width_px - 1, m.height_px - 1};
    u_lo = std::min(u_lo, uv->x());
    u_hi = std::max(u_hi, uv->x());
    v_lo = std::min(v_lo, uv->y());
    v_hi = std::max(v_hi, uv->y());
  }
  const auto clamp_px = [](double x, int size) {
    return static_cast<int>(std::clamp(x, -1.0, static_cast<double>(size)));
  };
  return {clamp_px(std::floor(u_lo), m.width_px), clamp_px(std::floor(v_lo), m.height_px),
          clamp_px(std::ceil(u_hi), m.width_px), clamp_px(std::ceil(v_hi), m.height_px)};
}

}  // namespace

CameraModel camera_model_from(const CameraSpec& camera) {
  if (camera.width_px <= 0 || camera.height_px <= 0 || !(camera.fx_px > 0) || !(camera.fy_px > 0)) {
    throw ConfigError("camera: width, height, fx and fy must be > 0");
  }
  CameraModel m;
  m.width_px = camera.width_px;
  m.height_px = camera.height_px;
  m.fx_px = camera.fx_px;
  m.fy_px = camera.fy_px;
  m.cx_px = camera.cx_px;
  m.cy_px = camera.cy_px;
  m.T_base_camera = to_isometry(camera.T_base_camera);
  m.exposure_us = camera.exposure_us;
  return m;
}

Eigen::Vector3d pixel_ray_camera(const CameraModel& m, double u, double v) {
  return Eigen::Vector3d((u - m.cx_px) / m.fx_px, (v - m.cy_px) / m.fy_px, 1).normalized();
}

std::optional<Eigen::Vector2d> project(const CameraModel& m, const Eigen::Vector3d& p_base_mm) {
  const Eigen::Vector3d p_camera = m.T_base_camera.inverse() * p_base_mm;
  if (p_camera.z() <= 1e-6) return std::nullopt;
  return Eigen::Vector2d(m.fx_px * p_camera.x() / p_camera.z() + m.cx_px, m.fy_px * p_camera.y() / p_camera.z() + m.cy_px);
}

std::vector<Cylinder> tool_solids(const Eigen::Isometry3d& T_base_tcp, double cup_diameter_mm) {
  Cylinder cup;
  cup.axis = T_base_tcp.linear().col(2);
  cup.center_mm = T_base_tcp * Eigen::Vector3d(0, 0, -kToolLengthMm / 2);
  cup.radius_mm = cup_diameter_mm / 2;
  cup.length_mm = kToolLengthMm;
  return {cup};
}

CameraRenderer::CameraRenderer(CameraModel model, CameraShading shading) : model_(model), shading_(shading) {
  if (model_.width_px <= 0 || model_.height_px <= 0 || !(model_.fx_px > 0) || !(model_.fy_px > 0)) {
    throw ConfigError("camera: width, height, fx and fy must be > 0");
  }
  if (!(shading_.nominal_exposure_us > 0) || !(model_.exposure_us > 0)) throw ConfigError("camera: exposure must be > 0");
}

std::uint8_t CameraRenderer::grey(const PixelHit& hit) const {
  double albedo = 0;
  switch (hit.surface) {
    case CameraSurface::none: return 0;
    case CameraSurface::pellet: albedo = shading_.pellet_albedo; break;
    case CameraSurface::floor: albedo = shading_.floor_albedo; break;
    case CameraSurface::wall: albedo = shading_.wall_albedo; break;
    case CameraSurface::tool: albedo = shading_.tool_albedo; break;
  }
  const double level = 255.0 * albedo * hit.cos_incidence * model_.exposure_us / shading_.nominal_exposure_us;
  return static_cast<std::uint8_t>(std::clamp(std::lround(level), 0L, 255L));
}

PixelHit CameraRenderer::trace(const CameraScene& scene, double u, double v) const {
  const std::vector<Solid> solids = solids_of(scene);
  std::vector<const Solid*> all;
  for (const Solid& s : solids) all.push_back(&s);
  const Eigen::Vector3d o = model_.T_base_camera.translation();
  return first_hit(scene.world.bin, all, o, model_.T_base_camera.linear() * pixel_ray_camera(model_, u, v));
}

camera::CameraFrame CameraRenderer::render(const CameraScene& scene) const { return render(scene, true); }

camera::CameraFrame CameraRenderer::render_reference(const CameraScene& scene) const { return render(scene, false); }

camera::CameraFrame CameraRenderer::render(const CameraScene& scene, bool cull) const {
  const std::vector<Solid> solids = solids_of(scene);
  const int tiles_u = (model_.width_px + kTile - 1) / kTile;
  const int tiles_v = (model_.height_px + kTile - 1) / kTile;
  std::vector<std::vector<const Solid*>> tiles(static_cast<std::size_t>(tiles_u) * static_cast<std::size_t>(tiles_v));
  for (const Solid& solid : solids) {
    const PixelBox box = cull ? project_bounds(model_, *solid.cylinder) : PixelBox{0, 0, model_.width_px - 1, model_.height_px - 1};
    if (box.u1 < 0 || box.v1 < 0 || box.u0 >= model_.width_px || box.v0 >= model_.height_px) continue;
    for (int tv = std::max(0, box.v0) / kTile; tv <= std::min(model_.height_px - 1, box.v1) / kTile; ++tv) {
      for (int tu = std::max(0, box.u0) / kTile; tu <= std::min(model_.width_px - 1, box.u1) / kTile; ++tu) {
        tiles[static_cast<std::size_t>(tv) * static_cast<std::size_t>(tiles_u) + static_cast<std::size_t>(tu)].push_back(&solid);
      }
    }
  }
  camera::CameraFrame frame;
  frame.width = model_.width_px;
  frame.height = model_.height_px;
  frame.exposure_us = model_.exposure_us;
  frame.pixels.resize(static_cast<std::size_t>(frame.width) * static_cast<std::size_t>(frame.height));
  const Eigen::Vector3d o = model_.T_base_camera.translation();
  const Eigen::Matrix3d R = model_.T_base_camera.linear();
  for (int v = 0; v < model_.height_px; ++v) {
    for (int u = 0; u < model_.width_px; ++u) {
      const auto& candidates = tiles[static_cast<std::size_t>(v / kTile) * static_cast<std::size_t>(tiles_u) +
                                     static_cast<std::size_t>(u / kTile)];
      const PixelHit hit = first_hit(scene.world.bin, candidates, o, R * pixel_ray_camera(model_, u, v));
      frame.pixels[static_cast<std::size_t>(v) * static_cast<std::size_t>(frame.width) + static_cast<std::size_t>(u)] = grey(hit);
    }
  }
  return frame;
}

}  // namespace pelletcell::sim
