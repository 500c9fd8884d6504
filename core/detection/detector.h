#pragma once
// One interface for every pellet detection method. Input: a cloud in the base frame (mm, z up)
// that may contain floor, bin walls, noise and outliers. Output: full cylinder poses.
// Methods: "model" (default, ours), "hough" and "average" (the seed report's), "ransac" (PCL).
#include <Eigen/Geometry>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "core/cloud/point_cloud.h"
#include "core/config/cell_config.h"
#include "core/geometry/cylinder.h"

namespace pelletcell {

// Where one sweep of the line scanner looked from. Once the floor is removed, a shadow and free
// floor both leave no data; the viewpoint tells them apart. The laser origin moves along
// sweep_direction (the laser plane is perpendicular to it); the detector rides beside it.
struct ScanView {
  Eigen::Vector3d laser_origin_mm = Eigen::Vector3d::Zero();     // at any one profile, base frame
  Eigen::Vector3d sweep_direction = Eigen::Vector3d::UnitX();    // unit, base frame
  Eigen::Vector3d detector_offset_mm = Eigen::Vector3d::Zero();  // detector - laser origin, base frame
};

// From the sensor pose at any one profile of a straight sweep and the detector's position in the
// sensor frame (config scanner.detector_p_sensor).
ScanView scan_view_from_pose(const Eigen::Isometry3d& T_base_sensor, const Eigen::Vector3d& p_sensor_detector_mm,
                             const Eigen::Vector3d& sweep_direction_base);

struct DetectionParams {
  PelletSpec pellet;
  BinSpec bin;
  ClassificationSpec classification;
  // The sweeps merged into the cloud; empty = unknown (then any wall or taller neighbour near a
  // hidden end is taken to possibly shadow it).
  std::vector<ScanView> views;
  // Seconds are not an input: a method must not read the clock to decide anything.
};

struct Detection {
  Cylinder pose;                         // center = middle of the axis segment; axis.z() >= 0
  PelletClass cls = PelletClass::tilted;
  double fit_rms_mm = 0;                 // residual of the supporting points to the model
  int support_points = 0;                // cloud points explained by this pellet
  double confidence = 0;                 // 0..1, method-specific
  // Whether the data fixes the centre along the axis (an end or cap seen). False: e.g. a lying
  // pellet with both ends hidden or shadowed; its centre may be off by axial_uncertainty_mm.
  bool axial_position_observed = true;
  double axial_uncertainty_mm = 0;
  // The stretch of the upper mantle the data shows, along pose.axis from pose.center (lo <= hi),
  // when the position along the axis is not observed: surface of this pellet for certain, so a
  // cup placed on it seals wherever the pellet really is. Both 0: none (or not this pellet's alone).
  double observed_run_lo_mm = 0, observed_run_hi_mm = 0;
};

class Detector {
 public:
  virtual ~Detector() = default;
  virtual std::string_view name() const = 0;
  virtual std::vector<Detection> detect(const PointCloud& cloud, const DetectionParams& params) = 0;
};

// Throws pelletcell::Error for an unknown method (the message lists the known ones).
std::unique_ptr<Detector> make_detector(std::string_view method);
std::vector<std::string> detector_names();

}  // namespace pelletcell
