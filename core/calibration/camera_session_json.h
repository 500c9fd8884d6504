#pragma once
// The camera calibration session file (JSON, docs/calibration.md): the image size, the board,
// and per view either an image file (the caller finds the corners) or the corners already found,
// plus where the board was: its pose in the base frame, or the flange pose with a board mounted
// on the flange at a known T_flange_board. Parsing works on text; reading files is the caller's
// business (image paths are kept as written, relative to the session file).
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/calibration/camera_calibration.h"
#include "core/geometry/kuka.h"

namespace pelletcell {

struct CameraSessionView {
  std::string image;                              // image file as written, or empty
  std::vector<Eigen::Vector2d> corners_px;        // when no image: the board's inner corners
  std::optional<KukaFrame> T_base_board;          // exactly one of these two
  std::optional<KukaFrame> T_base_flange;         // needs the session's T_flange_board
};

// Simulated sessions only: what the renderer used. Never used by the fit.
struct CameraSessionTruth {
  double fx_px = 0, fy_px = 0, cx_px = 0, cy_px = 0;
  KukaFrame T_base_camera;
  std::optional<KukaFrame> T_flange_board;  // when the board sits off its drawing value
};

struct CameraSession {
  int width_px = 0, height_px = 0;
  CheckerboardGeometry board;
  std::optional<KukaFrame> T_flange_board;
  std::vector<CameraSessionView> views;
  std::optional<CameraSessionTruth> truth;
};

// Throws FileFormatError naming `source` and the JSON path of the first bad element
// ("session.json: views[2].corners_px: expected 54 corners (9 x 6), got 53").
CameraSession parse_camera_session(std::string_view json_text, const std::string& source);
std::string format_camera_session(const CameraSession& session);

// The board's pose in the base frame for one view (T_base_flange * T_flange_board if the view
// gives the flange).
Eigen::Isometry3d view_T_base_board(const CameraSession& session, const CameraSessionView& view);

}  // namespace pelletcell
