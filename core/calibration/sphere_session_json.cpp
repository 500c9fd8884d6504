#include "core/calibration/sphere_session_json.h"

#include "core/calibration/session_json_util.h"
#include "core/common/error.h"

namespace pelletcell {

namespace {

using namespace session_json;
constexpr const char* kFormat = "pelletcell-sphere-calibration";
constexpr int kVersion = 1;
// This file has always said, for an unknown key in a pose, what a frame holds.
const std::string kFrameNote = " (a frame has x y z in mm, a b c in deg)";

}  // namespace

SphereSession parse_sphere_session(std::string_view text, const std::string& source) {
  const Ctx ctx{source};
  json root = parse_root(text, ctx, kFormat, kVersion);
  only_keys(ctx, root,
            {"format", "version", "sphere_radius_mm", "profiles", "nominal_T_flange_sensor",
             "true_T_flange_sensor"},
            "top level");

  SphereSession s;
  s.sphere_radius_mm = number(ctx, member(ctx, root, "sphere_radius_mm", "top level"), "sphere_radius_mm");
  if (!(s.sphere_radius_mm > 0)) ctx.fail("sphere_radius_mm", "must be > 0");
  if (root.contains("nominal_T_flange_sensor"))
    s.nominal_T_flange_sensor =
        frame(ctx, root["nominal_T_flange_sensor"], "nominal_T_flange_sensor", kFrameNote);
  if (root.contains("true_T_flange_sensor"))
    s.true_T_flange_sensor =
        frame(ctx, root["true_T_flange_sensor"], "true_T_flange_sensor", kFrameNote);

  const json& profiles = member(ctx, root, "profiles", "top level");
  if (!profiles.is_array()) ctx.fail("profiles", "expected an array");
  for (std::size_t i = 0; i < profiles.size(); ++i) {
    const std::string where = "profiles[" + std::to_string(i) + "]";
    const json& p = profiles[i];
    if (!p.is_object()) ctx.fail(where, "expected an object");
    only_keys(ctx, p, {"T_base_flange", "points_xz_mm", "station"}, where);
    SphereProfile prof;
    prof.T_base_flange = to_isometry(
        frame(ctx, member(ctx, p, "T_base_flange", where), where + ".T_base_flange", kFrameNote));
    const json& pts = member(ctx, p, "points_xz_mm", where);
    if (!pts.is_array()) ctx.fail(where + ".points_xz_mm", "expected an array of [x, z]");
    prof.p_sensor_mm.reserve(pts.size());
    for (std::size_t k = 0; k < pts.size(); ++k) {
      const std::string pw = where + ".points_xz_mm[" + std::to_string(k) + "]";
      const json& q = pts[k];
      if (!q.is_array() || q.size() != 2) ctx.fail(pw, "expected [x, z] as two numbers");
      prof.p_sensor_mm.emplace_back(number(ctx, q[0], pw), 0.0, number(ctx, q[1], pw));
    }
    int station = -1;
    if (p.contains("station")) station = integer(ctx, p["station"], where + ".station", 0, 1000000);
    s.profiles.push_back(std::move(prof));
    s.station_of_profile.push_back(station);
  }
  return s;
}

std::string format_sphere_session(const SphereSession& s) {
  json root{{"format", kFormat}, {"version", kVersion}, {"sphere_radius_mm", s.sphere_radius_mm}};
  if (s.nominal_T_flange_sensor) root["nominal_T_flange_sensor"] = frame_json(*s.nominal_T_flange_sensor);
  if (s.true_T_flange_sensor) root["true_T_flange_sensor"] = frame_json(*s.true_T_flange_sensor);
  json profiles = json::array();
  for (std::size_t i = 0; i < s.profiles.size(); ++i) {
    json pts = json::array();
    for (const auto& p : s.profiles[i].p_sensor_mm) pts.push_back({p.x(), p.z()});
    json p{{"T_base_flange", frame_json(to_kuka(s.profiles[i].T_base_flange))}, {"points_xz_mm", pts}};
    if (i < s.station_of_profile.size() && s.station_of_profile[i] >= 0)
      p["station"] = s.station_of_profile[i];
    profiles.push_back(std::move(p));
  }
  root["profiles"] = std::move(profiles);
  return root.dump() + "\n";
}

}  // namespace pelletcell
