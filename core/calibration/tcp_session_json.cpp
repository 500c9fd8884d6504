#include "core/calibration/tcp_session_json.h"

#include "core/calibration/session_json_util.h"
#include "core/common/error.h"

namespace pelletcell {

namespace {

using namespace session_json;
constexpr const char* kFormat = "pelletcell-tcp-calibration";
constexpr int kVersion = 1;

}  // namespace

TcpSession parse_tcp_session(std::string_view text, const std::string& source) {
  const Ctx ctx{source};
  json root = parse_root(text, ctx, kFormat, kVersion);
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
