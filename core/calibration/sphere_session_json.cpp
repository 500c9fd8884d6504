#include "core/calibration/sphere_session_json.h"

#include <nlohmann/json.hpp>

#include <cmath>

#include "core/common/error.h"

namespace pelletcell {

namespace {

using json = nlohmann::json;
constexpr const char* kFormat = "pelletcell-sphere-calibration";
constexpr int kVersion = 1;

struct Ctx {
  const std::string& source;
  [[noreturn]] void fail(const std::string& where, const std::string& what) const {
    throw FileFormatError(source + ": " + where + ": " + what);
  }
};

double number(const Ctx& ctx, const json& j, const std::string& where) {
  if (!j.is_number()) ctx.fail(where, "expected a number, got " + std::string(j.type_name()));
  const double v = j.get<double>();
  if (!std::isfinite(v)) ctx.fail(where, "not a finite number");
  return v;
}

const json& member(const Ctx& ctx, const json& obj, const char* key, const std::string& where) {
  const auto it = obj.find(key);
  if (it == obj.end()) ctx.fail(where, std::string("missing key \"") + key + "\"");
  return *it;
}

KukaFrame frame(const Ctx& ctx, const json& j, const std::string& where) {
  if (!j.is_object()) ctx.fail(where, "expected an object {x, y, z, a, b, c}");
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string& k = it.key();
    if (k != "x" && k != "y" && k != "z" && k != "a" && k != "b" && k != "c")
      ctx.fail(where, "unknown key \"" + k + "\" (a frame has x y z in mm, a b c in deg)");
  }
  KukaFrame f;
  f.x_mm = number(ctx, member(ctx, j, "x", where), where + ".x");
  f.y_mm = number(ctx, member(ctx, j, "y", where), where + ".y");
  f.z_mm = number(ctx, member(ctx, j, "z", where), where + ".z");
  f.a_deg = number(ctx, member(ctx, j, "a", where), where + ".a");
  f.b_deg = number(ctx, member(ctx, j, "b", where), where + ".b");
  f.c_deg = number(ctx, member(ctx, j, "c", where), where + ".c");
  return f;
}

json frame_json(const KukaFrame& f) {
  return json{{"x", f.x_mm}, {"y", f.y_mm}, {"z", f.z_mm},
              {"a", f.a_deg}, {"b", f.b_deg}, {"c", f.c_deg}};
}

}  // namespace

SphereSession parse_sphere_session(std::string_view text, const std::string& source) {
  const Ctx ctx{source};
  json root;
  try {
    root = json::parse(text.begin(), text.end());
  } catch (const json::parse_error& e) {
    throw FileFormatError(source + ": not valid JSON (byte " + std::to_string(e.byte) + ")");
  }
  if (!root.is_object()) ctx.fail("top level", "expected an object");
  const json& format = member(ctx, root, "format", "top level");
  if (!format.is_string() || format.get<std::string>() != kFormat)
    ctx.fail("format", std::string("expected \"") + kFormat + "\"");
  const json& version = member(ctx, root, "version", "top level");
  if (!version.is_number_integer() || version.get<int>() != kVersion)
    ctx.fail("version", "expected " + std::to_string(kVersion));
  for (auto it = root.begin(); it != root.end(); ++it) {
    const std::string& k = it.key();
    if (k != "format" && k != "version" && k != "sphere_radius_mm" && k != "profiles" &&
        k != "nominal_T_flange_sensor" && k != "true_T_flange_sensor")
      ctx.fail("top level", "unknown key \"" + k + "\"");
  }

  SphereSession s;
  s.sphere_radius_mm = number(ctx, member(ctx, root, "sphere_radius_mm", "top level"), "sphere_radius_mm");
  if (!(s.sphere_radius_mm > 0)) ctx.fail("sphere_radius_mm", "must be > 0");
  if (root.contains("nominal_T_flange_sensor"))
    s.nominal_T_flange_sensor = frame(ctx, root["nominal_T_flange_sensor"], "nominal_T_flange_sensor");
  if (root.contains("true_T_flange_sensor"))
    s.true_T_flange_sensor = frame(ctx, root["true_T_flange_sensor"], "true_T_flange_sensor");

  const json& profiles = member(ctx, root, "profiles", "top level");
  if (!profiles.is_array()) ctx.fail("profiles", "expected an array");
  for (std::size_t i = 0; i < profiles.size(); ++i) {
    const std::string where = "profiles[" + std::to_string(i) + "]";
    const json& p = profiles[i];
    if (!p.is_object()) ctx.fail(where, "expected an object");
    for (auto it = p.begin(); it != p.end(); ++it) {
      const std::string& k = it.key();
      if (k != "T_base_flange" && k != "points_xz_mm" && k != "station")
        ctx.fail(where, "unknown key \"" + k + "\"");
    }
    SphereProfile prof;
    prof.T_base_flange = to_isometry(frame(ctx, member(ctx, p, "T_base_flange", where), where + ".T_base_flange"));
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
    if (p.contains("station")) {
      if (!p["station"].is_number_integer() || p["station"].get<long long>() < 0 ||
          p["station"].get<long long>() > 1000000)
        ctx.fail(where + ".station", "expected an integer 0..1000000");
      station = p["station"].get<int>();
    }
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
