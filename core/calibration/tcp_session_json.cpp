#include "core/calibration/tcp_session_json.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <set>

#include "core/common/error.h"

namespace pelletcell {

namespace {

using json = nlohmann::json;
constexpr const char* kFormat = "pelletcell-tcp-calibration";
constexpr int kVersion = 1;

struct Ctx {
  const std::string& source;
  [[noreturn]] void fail(const std::string& where, const std::string& what) const {
    throw FileFormatError(source + ": " + where + ": " + what);
  }
};

void only_keys(const Ctx& ctx, const json& obj, const std::set<std::string>& allowed,
               const std::string& where) {
  for (auto it = obj.begin(); it != obj.end(); ++it)
    if (!allowed.count(it.key())) ctx.fail(where, "unknown key \"" + it.key() + "\"");
}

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
  only_keys(ctx, j, {"x", "y", "z", "a", "b", "c"}, where);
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
  return json{{"x", f.x_mm}, {"y", f.y_mm}, {"z", f.z_mm}, {"a", f.a_deg}, {"b", f.b_deg}, {"c", f.c_deg}};
}

}  // namespace

TcpSession parse_tcp_session(std::string_view text, const std::string& source) {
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
  only_keys(ctx, root,
            {"format", "version", "poses", "nominal_T_flange_tcp", "true_T_flange_tcp", "true_pivot_base_mm"},
            "top level");
  TcpSession s;
  if (root.contains("nominal_T_flange_tcp"))
    s.nominal_T_flange_tcp = frame(ctx, root["nominal_T_flange_tcp"], "nominal_T_flange_tcp");
  if (root.contains("true_T_flange_tcp"))
    s.true_T_flange_tcp = frame(ctx, root["true_T_flange_tcp"], "true_T_flange_tcp");
  if (root.contains("true_pivot_base_mm")) {
    const json& p = root["true_pivot_base_mm"];
    if (!p.is_array() || p.size() != 3) ctx.fail("true_pivot_base_mm", "expected [x, y, z] in mm");
    s.true_pivot_base_mm = Eigen::Vector3d(number(ctx, p[0], "true_pivot_base_mm[0]"),
                                           number(ctx, p[1], "true_pivot_base_mm[1]"),
                                           number(ctx, p[2], "true_pivot_base_mm[2]"));
  }
  const json& poses = member(ctx, root, "poses", "top level");
  if (!poses.is_array()) ctx.fail("poses", "expected an array");
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const std::string where = "poses[" + std::to_string(i) + "]";
    const json& p = poses[i];
    if (!p.is_object()) ctx.fail(where, "expected an object {\"T_base_flange\": {...}}");
    only_keys(ctx, p, {"T_base_flange"}, where);
    s.T_base_flange.push_back(frame(ctx, member(ctx, p, "T_base_flange", where), where + ".T_base_flange"));
  }
  return s;
}

std::string format_tcp_session(const TcpSession& s) {
  json root{{"format", kFormat}, {"version", kVersion}};
  if (s.nominal_T_flange_tcp) root["nominal_T_flange_tcp"] = frame_json(*s.nominal_T_flange_tcp);
  if (s.true_T_flange_tcp) root["true_T_flange_tcp"] = frame_json(*s.true_T_flange_tcp);
  if (s.true_pivot_base_mm)
    root["true_pivot_base_mm"] = {s.true_pivot_base_mm->x(), s.true_pivot_base_mm->y(), s.true_pivot_base_mm->z()};
  json poses = json::array();
  for (const auto& f : s.T_base_flange) poses.push_back(json{{"T_base_flange", frame_json(f)}});
  root["poses"] = std::move(poses);
  return root.dump() + "\n";
}

}  // namespace pelletcell
