// How long the simulated camera takes per frame: the culled render against the reference render
// (every pixel against every solid) on the same scenes, and a GRAB over loopback (render, encode,
// send, receive, decode). Prints a table; not a test.
//   ./build/bench/camera_render/bench_camera_render [repeats]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <random>

#include "core/config/config_loader.h"
#include "hal/camera/camera_source.h"
#include "sim_hal/camera/camera_renderer.h"
#include "sim_hal/camera/camera_stream_server.h"

using namespace pelletcell;
using namespace pelletcell::sim;

namespace {

// Randomly oriented pellets on a grid coarser than their bounding sphere (never overlapping),
// layer over layer inside the bin: a busy scene, not a physical pile.
std::vector<Cylinder> grid_pile(const BinSpec& bin, int count) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> g(0, 1);
  constexpr double kSpacing = 22;
  std::vector<Cylinder> pellets;
  for (double z = bin.floor_z_mm + 10; static_cast<int>(pellets.size()) < count; z += kSpacing) {
    for (double y = bin.y_min_mm + 11; y < bin.y_max_mm - 11 && static_cast<int>(pellets.size()) < count; y += kSpacing) {
      for (double x = bin.x_min_mm + 11; x < bin.x_max_mm - 11 && static_cast<int>(pellets.size()) < count; x += kSpacing) {
        Cylinder c;
        c.center_mm = {x, y, z};
        c.axis = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
        pellets.push_back(c);
      }
    }
  }
  return pellets;
}

template <typename F>
double median_ms(int repeats, F&& work) {
  std::vector<double> ms;
  for (int i = 0; i < repeats; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    work();
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  std::sort(ms.begin(), ms.end());
  return ms[ms.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  const int repeats = argc > 1 ? std::max(1, std::atoi(argv[1])) : 5;
  const CellConfig config = load_cell_config(default_config_path());
  const CameraRenderer renderer(camera_model_from(config.camera));
  std::printf("camera %d x %d, median of %d\n\n", config.camera.width_px, config.camera.height_px, repeats);
  std::printf("| pellets | render (culled) ms | reference (no culling) ms | same bytes |\n|---|---|---|---|\n");
  CameraScene scene;
  scene.world.bin = config.bin;
  for (const int pellets : {0, 30, 60, 120}) {
    scene.world.pellets = grid_pile(config.bin, pellets);
    camera::CameraFrame culled, reference;
    const double culled_ms = median_ms(repeats, [&] { culled = renderer.render(scene); });
    const double reference_ms = median_ms(std::min(repeats, 3), [&] { reference = renderer.render_reference(scene); });
    std::printf("| %d | %.1f | %.1f | %s |\n", pellets, culled_ms, reference_ms,
                culled.pixels == reference.pixels ? "yes" : "NO");
  }

  scene.world.pellets = grid_pile(config.bin, 30);
  CameraStreamServer server("127.0.0.1", 0, 5, [&] { return renderer.render(scene); });
  server.start();
  camera::CameraSourceSettings settings = camera::settings_from(config.camera);
  settings.driver = "sim";
  settings.port = server.port();
  auto source = camera::make_camera_source(settings);
  source->activate();
  const double render_ms = median_ms(repeats, [&] { renderer.render(scene); });
  const double grab_ms = median_ms(repeats, [&] { source->grab(5000); });
  std::printf("\n| 30 pellets over loopback | ms |\n|---|---|\n| render alone (baseline) | %.1f |\n| GRAB -> frame | %.1f |\n",
              render_ms, grab_ms);
  source->deactivate();
  server.stop();
  return 0;
}
