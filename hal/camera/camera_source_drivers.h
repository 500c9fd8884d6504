#pragma once
// Internal to hal_camera: the concrete sources behind make_camera_source().
#include <memory>

#include "hal/camera/camera_source.h"

namespace pelletcell::camera {

std::unique_ptr<CameraSource> make_sim_camera_source();
std::unique_ptr<CameraSource> make_replay_camera_source();
// Only in a build with Aravis (PELLETCELL_WITH_ARAVIS); aravis_camera_source.cpp.
std::unique_ptr<CameraSource> make_aravis_camera_source();

}  // namespace pelletcell::camera
