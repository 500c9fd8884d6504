// The simulated camera against geometry worked out here, not from a run: the pixel a known
// pellet's top face projects to is pellet-bright by the Lambert law, a floor pixel is floor, a
// pellet moved 5 mm moves its image by fx * 5 / depth pixels, the culled render equals the
// brute-force trace, the same world gives the same bytes, the tool occludes what is below it.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "core/common/error.h"
#include "core/config/config_loader.h"
#include "core/geometry/kuka.h"
#include "sim_hal/camera/camera_renderer.h"

using namespace pelletcell;
using namespace pelletcell::sim;

namespace {

const CellConfig& cell() {
  static const CellConfig config = load_cell_config(std::string(PELLETCELL_SOURCE_DIR) + "/config/sim-cell.yaml");
  return config;
}

Cylinder standing_pellet(double x, double y) {
  Cylinder c;
  c.radius_mm = cell().pellet.diameter_mm / 2;
  c.length_mm = cell().pellet.length_mm;
  c.center_mm = {x, y, cell().bin.floor_z_mm + c.length_mm / 2};
  c.axis = Eigen::Vector3d::UnitZ();
  return c;
}

CameraScene scene_with(std::vector<Cylinder> pellets) {
  CameraScene scene;
  scene.world.pellets = std::move(pellets);
  scene.world.bin = cell().bin;
  return scene;
}

// The pinhole model written out for this camera (KUKA C = 180: camera x = base x, camera
// y = -base y, camera z = -base z), independent of the renderer's project().
Eigen::Vector2d expected_pixel(const Eigen::Vector3d& p_base) {
  const CameraSpec& c = cell().camera;
  const KukaFrame& T = c.T_base_camera;
  REQUIRE(T.a_deg == 0);
  REQUIRE(T.b_deg == 0);
  REQUIRE(T.c_deg == 180);
  const double x = p_base.x() - T.x_mm, y = -(p_base.y() - T.y_mm), z = T.z_mm - p_base.z();
  return {c.fx_px * x / z + c.cx_px, c.fy_px * y / z + c.cy_px};
}

// Cosine between the base-frame ray through pixel (u, v) and the downward view: the Lambert
// factor of any horizontal surface facing up.
double cos_to_vertical(double u, double v) {
  const CameraSpec& c = cell().camera;
  const Eigen::Vector3d ray((u - c.cx_px) / c.fx_px, (v - c.cy_px) / c.fy_px, 1);
  return 1.0 / ray.norm();
}

std::uint8_t lambert(double albedo, double cos_incidence, double exposure_factor = 1) {
  return static_cast<std::uint8_t>(std::clamp(std::lround(255 * albedo * cos_incidence * exposure_factor), 0L, 255L));
}

// Centroid of the pixels brighter than the floor can be (pellet tops).
Eigen::Vector2d bright_centroid(const camera::CameraFrame& frame, int threshold) {
  double su = 0, sv = 0, n = 0;
  for (int v = 0; v < frame.height; ++v)
    for (int u = 0; u < frame.width; ++u)
      if (frame.at(u, v) > threshold) su += u, sv += v, n += 1;
  REQUIRE(n > 0);
  return {su / n, sv / n};
}

}  // namespace

TEST_CASE("a standing pellet's top is pellet-bright at its projected centre, the floor is floor", "[sim_camera]") {
  const CameraShading shading;
  const CameraRenderer renderer(camera_model_from(cell().camera), shading);
  const Cylinder pellet = standing_pellet(500, 10);
  const CameraScene scene = scene_with({pellet});
  const camera::CameraFrame frame = renderer.render(scene);
  REQUIRE(frame.width == cell().camera.width_px);
  REQUIRE(frame.height == cell().camera.height_px);

  const Eigen::Vector3d top_centre = pellet.center_mm + Eigen::Vector3d(0, 0, pellet.length_mm / 2);
  const Eigen::Vector2d uv = expected_pixel(top_centre);
  const auto projected = project(renderer.model(), top_centre);
  REQUIRE(projected);
  CHECK(projected->x() == Approx(uv.x()).margin(1e-9));
  CHECK(projected->y() == Approx(uv.y()).margin(1e-9));
  const int u = static_cast<int>(std::lround(uv.x())), v = static_cast<int>(std::lround(uv.y()));
  CHECK(frame.at(u, v) == lambert(shading.pellet_albedo, cos_to_vertical(u, v)));
  const PixelHit hit = renderer.trace(scene, u, v);
  CHECK(hit.surface == CameraSurface::pellet);
  CHECK(hit.index == 0);
  CHECK(hit.p_base_mm.z() == Approx(top_centre.z()));

  const Eigen::Vector3d on_floor(470, -20, cell().bin.floor_z_mm);
  const Eigen::Vector2d floor_uv = expected_pixel(on_floor);
  const int fu = static_cast<int>(std::lround(floor_uv.x())), fv = static_cast<int>(std::lround(floor_uv.y()));
  CHECK(frame.at(fu, fv) == lambert(shading.floor_albedo, cos_to_vertical(fu, fv)));
  CHECK(renderer.trace(scene, fu, fv).surface == CameraSurface::floor);
  CHECK(frame.at(fu, fv) < frame.at(u, v) / 2);  // the contrast the picture is for

  // Far off the axis the Lambert factor is well below 1 (0.865 in the corner of sim-cell.yaml's image).
  CHECK(cos_to_vertical(5, 5) < 0.9);
  CHECK(renderer.trace(scene, 5, 5).surface == CameraSurface::floor);
  CHECK(frame.at(5, 5) == lambert(shading.floor_albedo, cos_to_vertical(5, 5)));
  CHECK(frame.at(5, 5) < lambert(shading.floor_albedo, 1.0) - 5);
}

TEST_CASE("a pellet moved 5 mm along x moves its image by fx * 5 / depth pixels", "[sim_camera]") {
  const CameraRenderer renderer(camera_model_from(cell().camera));
  const int threshold = lambert(CameraShading{}.floor_albedo, 1.0) + 20;
  const Eigen::Vector2d before = bright_centroid(renderer.render(scene_with({standing_pellet(500, 10)})), threshold);
  const Eigen::Vector2d after = bright_centroid(renderer.render(scene_with({standing_pellet(505, 10)})), threshold);
  const double depth = cell().camera.T_base_camera.z_mm - (cell().bin.floor_z_mm + cell().pellet.length_mm);
  CHECK(after.x() - before.x() == Approx(cell().camera.fx_px * 5 / depth).margin(0.25));
  CHECK(after.y() - before.y() == Approx(0).margin(0.25));
}

TEST_CASE("the same world gives the same bytes; the culled render equals the full trace", "[sim_camera]") {
  std::mt19937 random(5);
  std::uniform_real_distribution<double> x(450, 550), y(-30, 30), tilt(-1, 1);
  std::vector<Cylinder> pile;
  for (int i = 0; i < 12; ++i) {
    Cylinder c = standing_pellet(x(random), y(random));
    c.axis = Eigen::Vector3d(tilt(random), tilt(random), 0.6).normalized();
    c.center_mm.z() += 10.0 * i / 12;
    pile.push_back(c);
  }
  const CameraRenderer renderer(camera_model_from(cell().camera));
  CameraScene scene = scene_with(pile);
  scene.tool = tool_solids(to_isometry(KukaFrame{520, -15, 200, 0, 0, 180}), 8);
  const camera::CameraFrame first = renderer.render(scene);
  const camera::CameraFrame again = renderer.render(scene_with(pile));
  CHECK(renderer.render(scene).pixels == first.pixels);
  CHECK(renderer.render_reference(scene).pixels == first.pixels);  // culling loses nothing
  CHECK(again.pixels != first.pixels);  // the tool is in the first picture

  int compared = 0, pellet_pixels = 0;
  for (int v = 0; v < first.height; v += 3) {
    for (int u = 0; u < first.width; u += 3) {
      const PixelHit hit = renderer.trace(scene, u, v);
      pellet_pixels += hit.surface == CameraSurface::pellet;
      REQUIRE(first.at(u, v) == renderer.grey(hit));
      ++compared;
    }
  }
  CHECK(compared > 100000);
  CHECK(pellet_pixels > 100);
}

TEST_CASE("the tool occludes the pellet below it and is dark", "[sim_camera]") {
  const CameraShading shading;
  const CameraRenderer renderer(camera_model_from(cell().camera), shading);
  CameraScene scene = scene_with({standing_pellet(500, 10)});
  const Eigen::Vector3d top_centre(500, 10, cell().bin.floor_z_mm + cell().pellet.length_mm);
  const Eigen::Vector2d uv = expected_pixel(top_centre);
  const int u = static_cast<int>(std::lround(uv.x())), v = static_cast<int>(std::lround(uv.y()));
  // Cup looking down (C = 180), lip 30 mm above the pellet: the camera sees the tool's top face.
  const Eigen::Isometry3d T_base_tcp = to_isometry(KukaFrame{500, 10, top_centre.z() + 30, 0, 0, 180});
  scene.tool = tool_solids(T_base_tcp, 8);
  REQUIRE(scene.tool.size() == 1);
  CHECK(scene.tool[0].center_mm.z() == Approx(top_centre.z() + 30 + 60));  // lip at the TCP, 120 mm long
  const PixelHit hit = renderer.trace(scene, u, v);
  CHECK(hit.surface == CameraSurface::tool);
  CHECK(renderer.render(scene).at(u, v) == lambert(shading.tool_albedo, cos_to_vertical(u, v)));
}

TEST_CASE("brightness scales with the exposure and saturates", "[sim_camera]") {
  const CameraShading shading;
  CameraModel model = camera_model_from(cell().camera);
  model.exposure_us = shading.nominal_exposure_us * 2;
  const CameraRenderer bright(model, shading);
  const CameraScene scene = scene_with({standing_pellet(500, 10)});
  const camera::CameraFrame frame = bright.render(scene);
  CHECK(frame.exposure_us == model.exposure_us);
  const Eigen::Vector2d floor_uv = expected_pixel({470, -20, cell().bin.floor_z_mm});
  const int fu = static_cast<int>(std::lround(floor_uv.x())), fv = static_cast<int>(std::lround(floor_uv.y()));
  CHECK(frame.at(fu, fv) == lambert(shading.floor_albedo, cos_to_vertical(fu, fv), 2.0));
  const Eigen::Vector2d top = expected_pixel({500, 10, cell().bin.floor_z_mm + cell().pellet.length_mm});
  CHECK(frame.at(static_cast<int>(std::lround(top.x())), static_cast<int>(std::lround(top.y()))) == 255);
}

TEST_CASE("a pixel that sees nothing is black; bad models and pellets are refused", "[sim_camera]") {
  CameraSpec up = cell().camera;
  up.T_base_camera = KukaFrame{500, 0, 900, 0, 0, 0};  // looking up, away from the floor
  const CameraRenderer renderer(camera_model_from(up));
  const camera::CameraFrame frame = renderer.render(scene_with({standing_pellet(500, 10)}));
  CHECK(std::all_of(frame.pixels.begin(), frame.pixels.end(), [](std::uint8_t p) { return p == 0; }));

  CameraSpec bad = cell().camera;
  bad.fx_px = 0;
  CHECK_THROWS_AS(camera_model_from(bad), ConfigError);
  Cylinder degenerate = standing_pellet(500, 0);
  degenerate.radius_mm = 0;
  const CameraRenderer good(camera_model_from(cell().camera));
  CHECK_THROWS_AS(good.render(scene_with({degenerate})), GeometryError);
}
