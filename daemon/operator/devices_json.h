#pragma once
// The real devices' status snapshot as the JSON object `status` shows under "devices".
#include <string>

#include "daemon/devices/real_cell_devices.h"

namespace pelletcell::daemon {

std::string devices_status_json(const devices::DevicesStatus& status);

}  // namespace pelletcell::daemon
