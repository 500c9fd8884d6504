#include "core/detection/common/exposure.h"

namespace pelletcell {

Exposure pellet_exposure(const HeightGrid& grid, const Cylinder& pellet, const ExposureParams& params) {
  return pellet_exposure(grid, pellet, params, [](const Eigen::Vector3f&) {});
}

}  // namespace pelletcell
