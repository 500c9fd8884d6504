#pragma once
// The camera-to-laser calibration session file (JSON, docs/calibration.md): the fixed camera's
// pose (from calibrate-camera) and per view the flange pose, the board pose as the camera saw it
// and the laser points on the board in the sensor frame (x, z). Simulated sessions also record
// the true mount (never used by the fit). Parsing works on text.
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/calibration/camera_laser.h"
#include "core/geometry/kuka.h"

namespace pelletcell {

struct CameraLaserSessionView {
  KukaFrame T_base_flange;
  KukaFrame T_camera_board;                // z = 0 of the board is the plane the laser crosses
  std::vector<Eigen::Vector3d> p_sensor_mm;  // y == 0
};

struct CameraLaserSession {
  KukaFrame T_base_camera;
  std::optional<KukaFrame> nominal_T_flange_sensor;
  std::optional<KukaFrame> true_T_flange_sensor;
  std::vector<CameraLaserSessionView> views;
};

// Throws FileFormatError naming `source` and the JSON path of the first bad element
// ("s.json: views[2].points_xz_mm[4]: expected [x, z] as two numbers").
CameraLaserSession parse_camera_laser_session(std::string_view json_text, const std::string& source);
std::string format_camera_laser_session(const CameraLaserSession& session);

// The views as the solver wants them in the flange frame: each camera plane carried through
// T_camera_flange = T_base_camera^-1 * T_base_flange, so the answer is T_flange_sensor even when
// the robot moved between views.
std::vector<LaserPlaneView> flange_frame_views(const CameraLaserSession& session);

}  // namespace pelletcell
