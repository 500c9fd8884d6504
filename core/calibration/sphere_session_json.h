#pragma once
// The sphere calibration session file (JSON, docs/calibration.md): the sphere radius, optionally
// the nominal mount, and per profile the flange pose (KUKA x y z a b c, mm/deg) and the profile
// points [x, z] (mm, sensor frame; y is 0 in the laser plane). Parsing works on text; reading
// the file is the caller's business.
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/calibration/sphere_hand_eye.h"
#include "core/geometry/kuka.h"

namespace pelletcell {

struct SphereSession {
  double sphere_radius_mm = 0;
  std::optional<KukaFrame> nominal_T_flange_sensor;  // start of the fit if the caller has none
  std::vector<SphereProfile> profiles;
  std::vector<int> station_of_profile;               // "station" per profile, or -1 if absent
  std::optional<KukaFrame> true_T_flange_sensor;     // simulated sessions only; never used to fit
};

// Throws FileFormatError naming `source` and the JSON path of the first bad element
// ("session.json: profiles[3].points_xz_mm[7]: expected [x, z] as two numbers").
SphereSession parse_sphere_session(std::string_view json_text, const std::string& source);

// The inverse of parse_sphere_session (numbers written with full double precision).
std::string format_sphere_session(const SphereSession& session);

}  // namespace pelletcell
