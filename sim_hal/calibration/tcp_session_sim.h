#pragma once
// A simulated TCP (pivot) calibration session: the tool tip of a robot with a known true
// T_flange_tcp is jogged onto one fixed point from several orientations; what the calibration
// gets are the flange poses the controller reports, off by the operator's touch error (the tip
// stops near the point, not on it) and the robot's own pose error.
#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "core/geometry/kuka.h"

namespace pelletcell {

struct TcpSessionPlan {
  int poses = 8;                    // the first straight down, the others tilted
  double tilt_deg = 30;             // tool axis from the vertical for the tilted poses
  double roll_step_deg = 67;        // each pose also turns about the tool axis differently
  Eigen::Vector3d pivot_base_mm{600, 150, 50};
  // Gaussian, per pose: the tip's miss of the point (per axis), and the reported flange pose's
  // error (translation per axis, rotation per axis about the flange origin).
  double touch_error_mm = 0.02;
  double flange_error_mm = 0;
  double flange_error_deg = 0;
};

struct SimulatedTcpSession {
  std::vector<Eigen::Isometry3d> T_base_flange;  // as reported
  std::vector<Eigen::Isometry3d> T_base_tcp;     // true tool poses (tip near the point)
  KukaFrame true_T_flange_tcp;
  Eigen::Vector3d pivot_base_mm = Eigen::Vector3d::Zero();
};

// The true tool orientations of the plan (tool z, the cup axis, pointing down at the point
// tilted by tilt_deg at azimuths spread evenly, the first straight down).
std::vector<Eigen::Matrix3d> tcp_plan_orientations(const TcpSessionPlan& plan);

// Deterministic for a seed. ConfigError for a plan with fewer than 1 pose or a negative error.
SimulatedTcpSession simulate_tcp_session(const KukaFrame& true_T_flange_tcp, const TcpSessionPlan& plan,
                                         std::uint64_t seed);

// `nominal` with its position moved by exactly offset_mm in a direction from the seed (the
// orientation kept: the pivot does not measure it).
KukaFrame offset_tcp(const KukaFrame& nominal, double offset_mm, std::uint64_t seed);

}  // namespace pelletcell
