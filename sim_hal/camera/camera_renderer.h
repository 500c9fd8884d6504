#pragma once
// The simulated camera's picture: a pinhole camera (the cell file's intrinsics and
// T_base_camera) ray-casts every pixel into the world of the laser model (pellets as solid
// cylinders, the bin floor plane, four thin walls) plus the tool, and shades the first hit
// Lambertian with the light at the camera (so every visible point is lit: no shadows).
// Deterministic: the same scene gives the same bytes. No noise, no lens distortion.
//
// Pixel convention (OpenCV): pixel (u, v) is centred on image coordinates (u, v); its ray in
// camera coordinates is ((u - cx) / fx, (v - cy) / fy, 1), z along the optical axis.
// Grey value = round(255 * albedo * cos(incidence) * exposure_us / nominal_exposure_us), clamped
// to 0..255; nothing hit: 0.
#include <Eigen/Geometry>
#include <optional>
#include <vector>

#include "core/config/cell_config.h"
#include "core/geometry/cylinder.h"
#include "hal/camera/camera_frame.h"
#include "sim_hal/scanner/laser_scanner_model.h"

namespace pelletcell::sim {

struct CameraModel {
  int width_px = 0, height_px = 0;
  double fx_px = 0, fy_px = 0, cx_px = 0, cy_px = 0;
  Eigen::Isometry3d T_base_camera = Eigen::Isometry3d::Identity();
  double exposure_us = 2000;
};
// ConfigError for a size or focal length the renderer cannot use.
CameraModel camera_model_from(const CameraSpec& camera);

struct CameraShading {
  double pellet_albedo = 0.85;  // machined metal pellets: bright
  double floor_albedo = 0.30;   // dark bin floor (what a vision cell is built for)
  double wall_albedo = 0.50;
  double tool_albedo = 0.15;    // black anodised tool
  double nominal_exposure_us = 2000;  // the exposure at which the albedos above are the grey levels
};

// What the scene holds: the laser model's world (pile + held pellet, bin) and tool solids.
struct CameraScene {
  ScanWorld world;
  std::vector<Cylinder> tool;  // base frame
};

enum class CameraSurface : std::uint8_t { none, pellet, floor, wall, tool };

struct PixelHit {
  CameraSurface surface = CameraSurface::none;
  int index = -1;            // into world.pellets (pellet) or tool (tool)
  double range_mm = 0;       // camera centre to the hit along the ray
  double cos_incidence = 0;  // between the surface normal and the way back to the camera
  Eigen::Vector3d p_base_mm = Eigen::Vector3d::Zero();
};

// The unit ray through pixel (u, v) in camera coordinates (u, v may be fractional).
Eigen::Vector3d pixel_ray_camera(const CameraModel& model, double u, double v);
// Image coordinates of a base-frame point; nullopt if it is not in front of the camera.
std::optional<Eigen::Vector2d> project(const CameraModel& model, const Eigen::Vector3d& p_base_mm);

// The tool as the camera sees it: the cup as a cylinder of the cup's diameter, 120 mm long,
// behind the TCP along the cup axis (-z of the TCP), so its lip is at the TCP.
std::vector<Cylinder> tool_solids(const Eigen::Isometry3d& T_base_tcp, double cup_diameter_mm);

class CameraRenderer {
 public:
  explicit CameraRenderer(CameraModel model, CameraShading shading = {});
  const CameraModel& model() const { return model_; }

  // The whole picture (counter, capture time left 0 for the caller). GeometryError for a
  // degenerate pellet (as the laser model).
  camera::CameraFrame render(const CameraScene& scene) const;
  // The same picture with every pixel tested against every solid (tests, the bench's baseline).
  camera::CameraFrame render_reference(const CameraScene& scene) const;
  // One pixel's first hit, without any culling: the reference the tests hold render() against.
  PixelHit trace(const CameraScene& scene, double u, double v) const;
  std::uint8_t grey(const PixelHit& hit) const;

 private:
  camera::CameraFrame render(const CameraScene& scene, bool cull) const;

  CameraModel model_;
  CameraShading shading_;
};

}  // namespace pelletcell::sim
