#include "core/calibration/session_json_util.h"

#include <cmath>

#include "core/common/error.h"

namespace pelletcell::session_json {

void Ctx::fail(const std::string& where, const std::string& what) const {
  throw FileFormatError(source + ": " + where + ": " + what);
}

json parse_root(std::string_view text, const Ctx& ctx, const char* format, int version) {
  json root;
  try {
    root = json::parse(text.begin(), text.end());
  } catch (const json::parse_error& e) {
    throw FileFormatError(ctx.source + ": not valid JSON (byte " + std::to_string(e.byte) + ")");
  }
  if (!root.is_object()) ctx.fail("top level", "expected an object");
  const json& f = member(ctx, root, "format", "top level");
  if (!f.is_string() || f.get<std::string>() != format)
    ctx.fail("format", std::string("expected \"") + format + "\"");
  const json& v = member(ctx, root, "version", "top level");
  if (!v.is_number_integer() || v.get<int>() != version)
    ctx.fail("version", "expected " + std::to_string(version));
  return root;
}

void only_keys(const Ctx& ctx, const json& obj, const std::set<std::string>& allowed,
               const std::string& where, const std::string& note) {
  for (auto it = obj.begin(); it != obj.end(); ++it)
    if (!allowed.count(it.key())) ctx.fail(where, "unknown key \"" + it.key() + "\"" + note);
}

double number(const Ctx& ctx, const json& j, const std::string& where) {
  if (!j.is_number()) ctx.fail(where, "expected a number, got " + std::string(j.type_name()));
  const double v = j.get<double>();
  if (!std::isfinite(v)) ctx.fail(where, "not a finite number");
  return v;
}

int integer(const Ctx& ctx, const json& j, const std::string& where, int lo, int hi) {
  if (!j.is_number_integer() || j.get<long long>() < lo || j.get<long long>() > hi)
    ctx.fail(where, "expected an integer " + std::to_string(lo) + ".." + std::to_string(hi));
  return j.get<int>();
}

const json& member(const Ctx& ctx, const json& obj, const char* key, const std::string& where) {
  const auto it = obj.find(key);
  if (it == obj.end()) ctx.fail(where, std::string("missing key \"") + key + "\"");
  return *it;
}

KukaFrame frame(const Ctx& ctx, const json& j, const std::string& where,
                const std::string& unknown_key_note) {
  if (!j.is_object()) ctx.fail(where, "expected an object {x, y, z, a, b, c}");
  only_keys(ctx, j, {"x", "y", "z", "a", "b", "c"}, where, unknown_key_note);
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

}  // namespace pelletcell::session_json
