#include "sim_hal/calibration/sphere_scan_sim.h"

#include <algorithm>
#include <cmath>
#include <optional>

#include "core/common/error.h"
#include "core/geometry/kuka.h"
#include "sim_hal/scanner/laser_scanner_model.h"

namespace pelletcell {

namespace {

struct Hit {
  double t;
  Eigen::Vector3d normal;  // outward
};

std::optional<Hit> hit_sphere(const SphereTarget& s, const Eigen::Vector3d& o,
                              const Eigen::Vector3d& d, double t_min) {
  const Eigen::Vector3d w = o - s.center_base_mm;
  const double b = w.dot(d);
  const double disc = b * b - (w.squaredNorm() - s.radius_mm * s.radius_mm);
  if (disc < 0) return std::nullopt;
  const double sq = std::sqrt(disc);
  for (const double t : {-b - sq, -b + sq}) {
    if (t > t_min) return Hit{t, (o + t * d - s.center_base_mm) / s.radius_mm};
  }
  return std::nullopt;
}

double angle_deg(double cosine) { return rad_to_deg(std::acos(std::clamp(cosine, -1.0, 1.0))); }

int quantise(double v_mm, double scale_mm, double offset_mm, int center) {
  const double raw = std::round((v_mm - offset_mm) / scale_mm) + center;
  if (!(raw >= 0 && raw <= 65535)) return -1;
  return static_cast<int>(raw);
}

}  // namespace

SphereScannerSim::SphereScannerSim(const ScannerSpec& spec, std::uint64_t seed, bool noiseless,
                                   double outlier_min_mm, double outlier_max_mm)
    : spec_(spec), noiseless_(noiseless), outlier_min_mm_(outlier_min_mm),
      outlier_max_mm_(outlier_max_mm), rng_(seed) {
  ScannerModelOptions options;
  options.outlier_min_mm = outlier_min_mm;
  options.outlier_max_mm = outlier_max_mm;
  const LaserScannerModel model(spec, seed, 0, options);  // validates the spec, gives the rays
  for (int i = 0; i < spec.points_per_profile; ++i) {
    const double theta = model.fan_angle_rad(i);
    ray_dirs_sensor_.emplace_back(std::sin(theta), 0.0, std::cos(theta));
  }
}

Profile SphereScannerSim::capture(const SphereTarget& target,
                                  const Eigen::Isometry3d& T_base_sensor) {
  if (!T_base_sensor.matrix().allFinite())
    throw GeometryError("sphere scanner: sensor pose is not finite");
  if (!(target.radius_mm > 0) || !target.center_base_mm.allFinite() ||
      !std::isfinite(target.floor_z_mm))
    throw GeometryError("sphere scanner: the sphere needs a finite centre and a radius > 0");
  const Eigen::Matrix3d R = T_base_sensor.linear();
  const Eigen::Vector3d origin = T_base_sensor.translation();
  const Eigen::Vector3d detector = T_base_sensor * spec_.detector_p_sensor_mm;
  Profile profile;
  const ProfileScaling& sc = profile.scaling;
  profile.x_raw.assign(ray_dirs_sensor_.size(), 0);
  profile.z_raw.assign(ray_dirs_sensor_.size(), Profile::kNoReflection);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> unit(0.0, 1.0);

  for (std::size_t i = 0; i < ray_dirs_sensor_.size(); ++i) {
    const Eigen::Vector3d d = R * ray_dirs_sensor_[i];
    std::optional<Hit> hit = hit_sphere(target, origin, d, 0.0);
    bool on_sphere = hit.has_value();
    if (!hit && std::abs(d.z()) > 1e-14) {
      const double t = (target.floor_z_mm - origin.z()) / d.z();
      if (t > 0) hit = Hit{t, Eigen::Vector3d(0, 0, origin.z() >= target.floor_z_mm ? 1.0 : -1.0)};
    }
    if (!hit) continue;
    const double z_true = hit->t * ray_dirs_sensor_[i].z();
    if (z_true < spec_.z_min_mm || z_true > spec_.z_max_mm) continue;
    const Eigen::Vector3d n = hit->normal.dot(d) > 0 ? Eigen::Vector3d(-hit->normal) : hit->normal;
    const Eigen::Vector3d p = origin + hit->t * d;
    const Eigen::Vector3d to_det = detector - p;
    const double view_cos = n.dot(to_det.normalized());
    if (angle_deg(-n.dot(d)) > spec_.max_incidence_deg) continue;
    if (view_cos <= 0) continue;  // the sphere faces away from the detector (convex: self-occlusion)
    if (!on_sphere) {
      const auto block = hit_sphere(target, p, to_det.normalized(), 1e-6);
      if (block && block->t < to_det.norm()) continue;  // the sphere shadows the floor point
    }
    if (angle_deg(view_cos) > spec_.max_incidence_deg) continue;

    double range = hit->t;
    if (!noiseless_) {
      range += spec_.noise_sigma_mm * gauss(rng_);
      if (unit(rng_) < spec_.outlier_probability) {
        const double size = outlier_min_mm_ + (outlier_max_mm_ - outlier_min_mm_) * unit(rng_);
        range += unit(rng_) < 0.5 ? -size : size;
      }
    }
    const double x = range * ray_dirs_sensor_[i].x();
    const double z = range * ray_dirs_sensor_[i].z();
    if (z < spec_.z_min_mm || z > spec_.z_max_mm) continue;
    const int x_raw = quantise(x, sc.x_scale_mm, sc.x_offset_mm, sc.raw_center);
    const int z_raw = quantise(z, sc.z_scale_mm, sc.z_offset_mm, sc.raw_center);
    if (x_raw < 0 || z_raw <= 0) continue;
    profile.x_raw[i] = static_cast<std::uint16_t>(x_raw);
    profile.z_raw[i] = static_cast<std::uint16_t>(z_raw);
  }
  return profile;
}

std::vector<Eigen::Vector3d> profile_points_sensor(const Profile& profile) {
  std::vector<Eigen::Vector3d> out;
  for (std::size_t i = 0; i < profile.size(); ++i) {
    if (!profile.valid(i)) continue;
    out.emplace_back(profile.scaling.x_mm(profile.x_raw[i]), 0.0,
                     profile.scaling.z_mm(profile.z_raw[i]));
  }
  return out;
}

}  // namespace pelletcell
