#include "core/common/error.h"
#include "hal/llt_scanner/profile_source_drivers.h"

namespace pelletcell::scanner {

std::unique_ptr<ProfileSource> make_replay_profile_source() {
  throw DeviceError("scanner driver 'replay': being implemented");
}

}  // namespace pelletcell::scanner
