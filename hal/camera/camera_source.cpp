// The camera source factory, the cell-file settings and the names used in messages.
#include "hal/camera/camera_source.h"

#include "core/common/error.h"
#include "hal/camera/camera_source_drivers.h"

namespace pelletcell::camera {

const char* to_string(CameraState state) {
  switch (state) {
    case CameraState::unconfigured: return "unconfigured";
    case CameraState::inactive: return "inactive";
    case CameraState::connected: return "connected";
    case CameraState::disconnected: return "disconnected";
  }
  return "?";
}

CameraSourceSettings settings_from(const CameraSpec& camera) {
  CameraSourceSettings s;
  s.driver = camera.driver;
  s.address = camera.address;
  s.port = camera.port;
  s.replay_dir = camera.replay_dir;
  s.timeout_ms = camera.timeout_ms;
  s.exposure_us = camera.exposure_us;
  return s;
}

std::string device_name(const CameraSourceSettings& settings) {
  if (settings.driver == "replay") return "camera replay " + settings.replay_dir;
  if (settings.driver == "aravis") return "camera aravis " + settings.address;
  return "camera " + settings.address + ":" + std::to_string(settings.port);
}

std::unique_ptr<CameraSource> make_camera_source(const CameraSourceSettings& settings) {
  std::unique_ptr<CameraSource> source;
  if (settings.driver == "sim") {
    source = make_sim_camera_source();
  } else if (settings.driver == "replay") {
    source = make_replay_camera_source();
  } else if (settings.driver == "aravis") {
#ifdef PELLETCELL_WITH_ARAVIS
    source = make_aravis_camera_source();
#else
    // Configured without aravis-0.8 (libaravis-dev) or with PELLETCELL_WITH_ARAVIS=OFF.
    throw DeviceError("camera aravis: built without Aravis (GigE Vision): install libaravis-dev and reconfigure");
#endif
  } else {
    throw ConfigError("camera: unknown driver '" + settings.driver + "' (sim, replay, aravis)");
  }
  source->configure(settings);
  return source;
}

}  // namespace pelletcell::camera
