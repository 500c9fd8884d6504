#pragma once
// What a solver's refusal says: the calibration suites check the words (too few views, one-axis
// rotation, ...), and "" when it did not refuse.
#include <string>

#include "core/calibration/sphere_hand_eye.h"  // CalibrationRefused

namespace pelletcell::test {

template <class Solve>
std::string refusal_of(Solve&& solve) {
  try {
    solve();
  } catch (const CalibrationRefused& e) {
    return e.what();
  }
  return "";
}

}  // namespace pelletcell::test
