#pragma once
// Internal to core/calibration: one number printed into a refusal or a report line, as the
// solvers word them ("condition %.1f exceeds ..."), without iostreams.
#include <cstdio>
#include <string>

namespace pelletcell::calibration_text {

inline std::string fmt(const char* format, double value) {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, value);
  return buf;
}

}  // namespace pelletcell::calibration_text
