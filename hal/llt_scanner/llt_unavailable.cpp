// The llt factory of a build without Aravis: a clear refusal instead of a driver that pretends.
#include "core/common/error.h"
#include "hal/llt_scanner/llt_profile_source.h"

namespace pelletcell::scanner {

std::unique_ptr<LltProfileSource> make_llt_profile_source(const LltSettings&) {
  throw DeviceError(
      "scanner driver 'llt' (a real scanCONTROL over GigE Vision) is not available: built without Aravis "
      "(apt install libaravis-dev, then reconfigure with -DPELLETCELL_WITH_ARAVIS=ON); use driver 'sim' or 'replay'");
}

bool llt_driver_available() { return false; }

}  // namespace pelletcell::scanner
