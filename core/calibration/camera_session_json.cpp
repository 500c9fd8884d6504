#include "core/calibration/camera_session_json.h"

#include "core/calibration/session_json_util.h"
#include "core/common/error.h"

namespace pelletcell {

namespace {

using namespace session_json;
constexpr const char* kFormat = "pelletcell-camera-calibration";
constexpr int kVersion = 1;

}  // namespace

CameraSession parse_camera_session(std::string_view text, const std::string& source) {
  const Ctx ctx{source};
  json root = parse_root(text, ctx, kFormat, kVersion);
  only_keys(ctx, root, {"format", "version", "image_size", "board", "T_flange_board", "views", "truth"},
            "top level");

  CameraSession s;
  const json& size = member(ctx, root, "image_size", "top level");
  if (!size.is_array() || size.size() != 2) ctx.fail("image_size", "expected [width, height] in px");
  s.width_px = integer(ctx, size[0], "image_size[0]", 16, 100000);
  s.height_px = integer(ctx, size[1], "image_size[1]", 16, 100000);

  const json& board = member(ctx, root, "board", "top level");
  if (!board.is_object()) ctx.fail("board", "expected {inner_cols, inner_rows, square_mm}");
  only_keys(ctx, board, {"inner_cols", "inner_rows", "square_mm"}, "board");
  s.board.inner_cols = integer(ctx, member(ctx, board, "inner_cols", "board"), "board.inner_cols", 2, 100);
  s.board.inner_rows = integer(ctx, member(ctx, board, "inner_rows", "board"), "board.inner_rows", 2, 100);
  s.board.square_mm = number(ctx, member(ctx, board, "square_mm", "board"), "board.square_mm");
  if (!(s.board.square_mm > 0)) ctx.fail("board.square_mm", "must be > 0");
  if (root.contains("T_flange_board")) s.T_flange_board = frame(ctx, root["T_flange_board"], "T_flange_board");

  if (root.contains("truth")) {
    const json& t = root["truth"];
    if (!t.is_object()) ctx.fail("truth", "expected an object");
    only_keys(ctx, t, {"fx_px", "fy_px", "cx_px", "cy_px", "T_base_camera", "T_flange_board"}, "truth");
    CameraSessionTruth truth;
    truth.fx_px = number(ctx, member(ctx, t, "fx_px", "truth"), "truth.fx_px");
    truth.fy_px = number(ctx, member(ctx, t, "fy_px", "truth"), "truth.fy_px");
    truth.cx_px = number(ctx, member(ctx, t, "cx_px", "truth"), "truth.cx_px");
    truth.cy_px = number(ctx, member(ctx, t, "cy_px", "truth"), "truth.cy_px");
    truth.T_base_camera = frame(ctx, member(ctx, t, "T_base_camera", "truth"), "truth.T_base_camera");
    if (t.contains("T_flange_board")) truth.T_flange_board = frame(ctx, t["T_flange_board"], "truth.T_flange_board");
    s.truth = truth;
  }

  const auto n_corners = static_cast<std::size_t>(s.board.inner_cols * s.board.inner_rows);
  const json& views = member(ctx, root, "views", "top level");
  if (!views.is_array()) ctx.fail("views", "expected an array");
  for (std::size_t i = 0; i < views.size(); ++i) {
    const std::string where = "views[" + std::to_string(i) + "]";
    const json& v = views[i];
    if (!v.is_object()) ctx.fail(where, "expected an object");
    only_keys(ctx, v, {"image", "corners_px", "T_base_board", "T_base_flange"}, where);
    CameraSessionView view;
    if (v.contains("image") == v.contains("corners_px"))
      ctx.fail(where, "needs exactly one of \"image\" (a file) and \"corners_px\"");
    if (v.contains("image")) {
      if (!v["image"].is_string() || v["image"].get<std::string>().empty())
        ctx.fail(where + ".image", "expected a file name");
      view.image = v["image"].get<std::string>();
    } else {
      const json& c = v["corners_px"];
      if (!c.is_array() || c.size() != n_corners)
        ctx.fail(where + ".corners_px",
                 "expected " + std::to_string(n_corners) + " corners (" +
                     std::to_string(s.board.inner_cols) + " x " + std::to_string(s.board.inner_rows) +
                     "), got " + (c.is_array() ? std::to_string(c.size()) : std::string(c.type_name())));
      for (std::size_t k = 0; k < c.size(); ++k) {
        const std::string cw = where + ".corners_px[" + std::to_string(k) + "]";
        if (!c[k].is_array() || c[k].size() != 2) ctx.fail(cw, "expected [u, v] as two numbers");
        const double u = number(ctx, c[k][0], cw), vv = number(ctx, c[k][1], cw);
        if (u < -0.5 || vv < -0.5 || u > s.width_px - 0.5 || vv > s.height_px - 0.5)
          ctx.fail(cw, "outside the " + std::to_string(s.width_px) + " x " +
                           std::to_string(s.height_px) + " image");
        view.corners_px.emplace_back(u, vv);
      }
    }
    if (v.contains("T_base_board") == v.contains("T_base_flange"))
      ctx.fail(where, "needs exactly one of \"T_base_board\" and \"T_base_flange\"");
    if (v.contains("T_base_board")) {
      view.T_base_board = frame(ctx, v["T_base_board"], where + ".T_base_board");
    } else {
      if (!s.T_flange_board)
        ctx.fail(where + ".T_base_flange", "a flange pose needs the session's \"T_flange_board\"");
      view.T_base_flange = frame(ctx, v["T_base_flange"], where + ".T_base_flange");
    }
    s.views.push_back(std::move(view));
  }
  return s;
}

std::string format_camera_session(const CameraSession& s) {
  json root{{"format", kFormat},
            {"version", kVersion},
            {"image_size", {s.width_px, s.height_px}},
            {"board",
             {{"inner_cols", s.board.inner_cols},
              {"inner_rows", s.board.inner_rows},
              {"square_mm", s.board.square_mm}}}};
  if (s.T_flange_board) root["T_flange_board"] = frame_json(*s.T_flange_board);
  if (s.truth)
    root["truth"] = json{{"fx_px", s.truth->fx_px}, {"fy_px", s.truth->fy_px},
                         {"cx_px", s.truth->cx_px}, {"cy_px", s.truth->cy_px},
                         {"T_base_camera", frame_json(s.truth->T_base_camera)}};
  if (s.truth && s.truth->T_flange_board) root["truth"]["T_flange_board"] = frame_json(*s.truth->T_flange_board);
  // One view a line: a session stays readable and diffable.
  std::string views_text;
  for (const auto& v : s.views) {
    json j = json::object();
    if (!v.image.empty()) {
      j["image"] = v.image;
    } else {
      json c = json::array();
      for (const auto& p : v.corners_px) c.push_back({p.x(), p.y()});
      j["corners_px"] = std::move(c);
    }
    if (v.T_base_board) j["T_base_board"] = frame_json(*v.T_base_board);
    if (v.T_base_flange) j["T_base_flange"] = frame_json(*v.T_base_flange);
    views_text += (views_text.empty() ? "\n  " : ",\n  ") + j.dump();
  }
  root["views"] = json::array();
  std::string text = root.dump();  // keys sorted: "views" is the last one, written as []
  if (text.size() < 3 || text.compare(text.size() - 3, 3, "[]}") != 0)
    throw GeometryError("camera session: unexpected JSON layout");
  text.replace(text.size() - 3, 2, "[" + views_text + "\n]");
  return text + "\n";
}

Eigen::Isometry3d view_T_base_board(const CameraSession& session, const CameraSessionView& view) {
  if (view.T_base_board) return to_isometry(*view.T_base_board);
  if (!view.T_base_flange || !session.T_flange_board)
    throw GeometryError("camera session view: no board pose (T_base_board or T_base_flange + T_flange_board)");
  return to_isometry(*view.T_base_flange) * to_isometry(*session.T_flange_board);
}

}  // namespace pelletcell
