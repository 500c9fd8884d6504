#include "core/calibration/camera_laser_session_json.h"

#include "core/calibration/session_json_util.h"
#include "core/common/error.h"

namespace pelletcell {

namespace {

using namespace session_json;
constexpr const char* kFormat = "pelletcell-camera-laser-calibration";
constexpr int kVersion = 1;

}  // namespace

CameraLaserSession parse_camera_laser_session(std::string_view text, const std::string& source) {
  const Ctx ctx{source};
  json root = parse_root(text, ctx, kFormat, kVersion);
  only_keys(ctx, root,
            {"format", "version", "T_base_camera", "views", "nominal_T_flange_sensor", "true_T_flange_sensor"},
            "top level");
  CameraLaserSession s;
  s.T_base_camera = frame(ctx, member(ctx, root, "T_base_camera", "top level"), "T_base_camera");
  if (root.contains("nominal_T_flange_sensor"))
    s.nominal_T_flange_sensor = frame(ctx, root["nominal_T_flange_sensor"], "nominal_T_flange_sensor");
  if (root.contains("true_T_flange_sensor"))
    s.true_T_flange_sensor = frame(ctx, root["true_T_flange_sensor"], "true_T_flange_sensor");
  const json& views = member(ctx, root, "views", "top level");
  if (!views.is_array()) ctx.fail("views", "expected an array");
  for (std::size_t i = 0; i < views.size(); ++i) {
    const std::string where = "views[" + std::to_string(i) + "]";
    const json& v = views[i];
    if (!v.is_object()) ctx.fail(where, "expected an object");
    only_keys(ctx, v, {"T_base_flange", "T_camera_board", "points_xz_mm"}, where);
    CameraLaserSessionView view;
    view.T_base_flange = frame(ctx, member(ctx, v, "T_base_flange", where), where + ".T_base_flange");
    view.T_camera_board = frame(ctx, member(ctx, v, "T_camera_board", where), where + ".T_camera_board");
    const json& pts = member(ctx, v, "points_xz_mm", where);
    if (!pts.is_array()) ctx.fail(where + ".points_xz_mm", "expected an array of [x, z]");
    for (std::size_t k = 0; k < pts.size(); ++k) {
      const std::string pw = where + ".points_xz_mm[" + std::to_string(k) + "]";
      const json& q = pts[k];
      if (!q.is_array() || q.size() != 2) ctx.fail(pw, "expected [x, z] as two numbers");
      view.p_sensor_mm.emplace_back(number(ctx, q[0], pw), 0.0, number(ctx, q[1], pw));
    }
    s.views.push_back(std::move(view));
  }
  return s;
}

std::string format_camera_laser_session(const CameraLaserSession& s) {
  json root{{"format", kFormat}, {"version", kVersion}, {"T_base_camera", frame_json(s.T_base_camera)}};
  if (s.nominal_T_flange_sensor) root["nominal_T_flange_sensor"] = frame_json(*s.nominal_T_flange_sensor);
  if (s.true_T_flange_sensor) root["true_T_flange_sensor"] = frame_json(*s.true_T_flange_sensor);
  json views = json::array();
  for (const auto& v : s.views) {
    json pts = json::array();
    for (const auto& p : v.p_sensor_mm) pts.push_back({p.x(), p.z()});
    views.push_back(json{{"T_base_flange", frame_json(v.T_base_flange)},
                         {"T_camera_board", frame_json(v.T_camera_board)},
                         {"points_xz_mm", std::move(pts)}});
  }
  root["views"] = std::move(views);
  return root.dump() + "\n";
}

std::vector<LaserPlaneView> flange_frame_views(const CameraLaserSession& s) {
  const Eigen::Isometry3d T_camera_base = to_isometry(s.T_base_camera).inverse();
  std::vector<LaserPlaneView> out;
  out.reserve(s.views.size());
  for (const auto& v : s.views) {
    LaserPlaneView lv;
    Eigen::Vector3d n_camera;
    double d_camera = 0;
    board_plane(to_isometry(v.T_camera_board), n_camera, d_camera);
    plane_in_frame(T_camera_base * to_isometry(v.T_base_flange), n_camera, d_camera, lv.n_A, lv.d_A_mm);
    lv.p_sensor_mm = v.p_sensor_mm;
    out.push_back(std::move(lv));
  }
  return out;
}

}  // namespace pelletcell
