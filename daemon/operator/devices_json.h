#pragma once
// The real devices' status snapshot as the JSON object `status` shows under "devices".
#include <string>

#include "daemon/devices/camera_link.h"
#include "daemon/devices/real_cell_devices.h"

namespace pelletcell::daemon {

std::string devices_status_json(const devices::DevicesStatus& status);

// The camera link's status as {"state","device","frames","failures","last_error","width",
// "height","counter","latest_age_ms"} (age null before the first frame).
std::string camera_status_json(const devices::CameraLinkStatus& status);
// A devices JSON object (real or fake) with "camera" added; text that is not an object is kept
// under "devices".
std::string with_camera_json(const std::string& devices_json, const devices::CameraLinkStatus& camera);

}  // namespace pelletcell::daemon
