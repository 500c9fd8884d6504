#pragma once
// Scanner-to-flange calibration of a laser line profiler with the sphere method: the robot shows
// the scanner a sphere of known radius from many poses; every profile point, carried into the base
// frame through its flange pose and the unknown mount X = T_flange_sensor, must lie on one sphere.
// We minimise  sum_ij rho(|T_base_flange_i * X * p_sensor_ij - c_base| - R)  over X (6 DoF) and
// the centre c_base (3) with a damped Gauss-Newton (Levenberg-Marquardt) and a robust Cauchy loss,
// starting from the nominal mount. Fitting all points at once avoids the +- ambiguity of fitting
// one circle per profile first (docs/calibration.md).
#include <Eigen/Geometry>
#include <array>
#include <string>
#include <vector>

#include "core/common/error.h"
#include "core/geometry/kuka.h"

namespace pelletcell {

// The poses do not constrain the mount (too few profiles, rotations about parallel axes, ...),
// or the solver did not converge. The message says which and what to change.
class CalibrationRefused : public Error {
 public:
  using Error::Error;
};

// One laser profile of the sphere: the flange pose at the shutter and the valid points (mm) in
// the sensor frame (laser plane x-z, y == 0 for a line profiler).
struct SphereProfile {
  Eigen::Isometry3d T_base_flange = Eigen::Isometry3d::Identity();
  std::vector<Eigen::Vector3d> p_sensor_mm;
};

struct SphereCalibrationOptions {
  double sphere_radius_mm = 0;                  // known radius of the target (> 0)
  KukaFrame initial_T_flange_sensor;            // the nominal mount (config scanner.T_flange_sensor)
  int min_profiles = 6;                         // refuse fewer usable profiles
  int min_points_per_profile = 5;               // profiles with fewer points are not used
  double max_correlation = 0.8;                 // refuse if two mount parameters correlate more
  double rank_tolerance = 1e-9;                 // relative eigenvalue of the scaled normal matrix
  int max_iterations = 100;
  // Cauchy scale = cauchy_factor * robust sigma (1.4826 MAD) of the residuals, re-estimated each
  // iteration but never below min_scale_mm, so a 2..8 mm back reflection has almost no pull.
  double cauchy_factor = 3.0;
  double min_scale_mm = 1e-3;
  double max_rms_mm = 1.0;                      // refuse a fit whose inlier RMS is worse
};

// Mount parameters in the order x y z (mm) a b c (deg), as KUKA writes a frame.
using MountVector = std::array<double, 6>;

struct SphereCalibrationResult {
  Eigen::Isometry3d T_flange_sensor = Eigen::Isometry3d::Identity();
  KukaFrame mount;                               // T_flange_sensor in KUKA x y z a b c
  Eigen::Vector3d center_base_mm = Eigen::Vector3d::Zero();
  double rms_mm = 0;                             // point-to-sphere RMS of the inliers
  double robust_sigma_mm = 0;                    // 1.4826 MAD of all residuals
  int profiles_used = 0;
  int points_used = 0;
  int inliers = 0;                               // points with |r| < 3 robust sigma
  int iterations = 0;
  // Standard deviations from the covariance sigma^2 (J^T W J)^-1:
  MountVector mount_sigma{};                     // of x y z (mm) a b c (deg); x y z carry the
                                                 // lever arm from the sensor origin to the data
  // The same uncertainty in the frame where it is least correlated: rotation (deg) about the
  // sensor axes through the centroid of the measured points, and the centroid's position (mm).
  std::array<double, 3> rotation_sigma_deg{};
  std::array<double, 3> centroid_sigma_mm{};
  std::array<double, 3> center_sigma_mm{};
  Eigen::Vector3d p_ref_sensor_mm = Eigen::Vector3d::Zero();  // that centroid, sensor frame
  // Largest |correlation| between two of the six mount parameters (rotation and centroid form),
  // and which pair (indices 0..2 rotation about x y z, 3..5 centroid x y z).
  double max_mount_correlation = 0;
  std::array<int, 2> max_correlation_pair{};
  double min_scaled_eigenvalue = 0;               // of the column-scaled normal matrix
};

// Throws CalibrationRefused (poses do not constrain the mount, too few profiles, no convergence,
// fit worse than max_rms_mm) and GeometryError for non-finite input.
SphereCalibrationResult calibrate_scanner_sphere(const std::vector<SphereProfile>& profiles,
                                                 const SphereCalibrationOptions& options);

// Prediction on profiles the fit did not use: the residuals |T_i X p - c| - R of their points
// under the fitted mount and centre, and the centre those profiles alone give with X held fixed.
struct SpherePredictionCheck {
  int profiles = 0;
  int points = 0;
  double rms_mm = 0;               // of the points within 3 robust sigma (outliers excluded)
  double max_abs_mm = 0;           // of the same points
  double center_shift_mm = 0;      // |centre from these profiles - fitted centre|
};

SpherePredictionCheck check_sphere_prediction(const SphereCalibrationResult& fit,
                                              const std::vector<SphereProfile>& profiles,
                                              double sphere_radius_mm);

std::string describe(const SphereCalibrationResult& r);

}  // namespace pelletcell
