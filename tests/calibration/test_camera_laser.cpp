// Camera to laser (Zhang & Pless) against simulator truth: the robot holds the scanner still at
// one flange pose, the board is shown at several tilts; the truth is T_camera_sensor =
// T_base_camera^-1 * T_base_flange * T_flange_sensor with the sim cell's camera and mount.
#include <catch2/catch.hpp>

#include <cmath>

#include "core/calibration/camera_laser.h"
#include "core/common/error.h"
#include "sim_hal/calibration/camera_laser_sim.h"
#include "tests/calibration/refusal.h"

using namespace pelletcell;

namespace {

Eigen::Isometry3d truth() {
  const Eigen::Isometry3d T_base_camera = to_isometry({500, 0, 900, 0, 0, 180});
  const Eigen::Isometry3d T_base_flange = to_isometry({520, -160, 610, 10, -15, 170});
  const Eigen::Isometry3d T_flange_sensor = to_isometry({0, 0, 60, 90, 0, 0});
  return T_base_camera.inverse() * T_base_flange * T_flange_sensor;
}

std::string refusal(const std::vector<LaserPlaneView>& v) {
  return test::refusal_of([&] { calibrate_camera_laser(v); });
}

std::vector<LaserPlaneView> views_of(const std::vector<SimulatedLaserBoardView>& sim) {
  std::vector<LaserPlaneView> out;
  for (const auto& s : sim) out.push_back(s.view);
  return out;
}

}  // namespace

TEST_CASE("camera-laser: the simulated points lie on the true board plane", "[calibration][camera_laser]") {
  LaserBoardPlan plan;
  plan.noise_mm = 0;
  const auto T = truth();
  const auto sim = simulate_laser_board_views(T, plan, 1);
  REQUIRE(sim.size() == 8);
  for (const auto& s : sim) {
    CHECK(s.view.p_sensor_mm.size() > 50);
    for (const auto& p : s.view.p_sensor_mm) {
      CHECK(std::abs(s.view.n_A.dot(T * p) - s.view.d_A_mm) < 1e-9);
      CHECK(p.y() == 0);
      CHECK(p.z() >= 190);
      CHECK(p.z() <= 290);
      // Inside the board.
      const Eigen::Vector3d b = s.T_A_board.inverse() * (T * p);
      CHECK(std::abs(b.x()) <= 125 + 1e-9);
      CHECK(std::abs(b.y()) <= 87.5 + 1e-9);
    }
  }
}

TEST_CASE("camera-laser: exact planes and points give the exact pose", "[calibration][camera_laser]") {
  LaserBoardPlan plan;
  plan.noise_mm = 0;
  for (const int n : {5, 8}) {
    plan.views = n;
    const auto r = calibrate_camera_laser(views_of(simulate_laser_board_views(truth(), plan, 2)));
    CHECK(translation_distance_mm(r.T_A_sensor, truth()) < 1e-6);
    CHECK(rotation_distance_deg(r.T_A_sensor, truth()) < 1e-6);
    // The linear start is right on exact data up to its conditioning (5 views: 10 constraints
    // for 9 unknowns; 3e-5 mm measured); the refinement makes it exact.
    CHECK(translation_distance_mm(r.linear_T_A_sensor, truth()) < 1e-3);
    CHECK(rotation_distance_deg(r.linear_T_A_sensor, truth()) < 1e-3);
    CHECK(r.rms_mm < 1e-9);
  }
}

TEST_CASE("camera-laser: with range noise the error stays within the covariance", "[calibration][camera_laser]") {
  LaserBoardPlan plan;  // 0.012 mm range noise, exact planes: the covariance's own assumption
  double worst_t = 0, worst_r = 0;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const auto r = calibrate_camera_laser(views_of(simulate_laser_board_views(truth(), plan, seed)));
    const Eigen::Isometry3d E = truth().inverse() * r.T_A_sensor;  // error in the sensor frame
    const Eigen::AngleAxisd aa(E.linear());
    const Eigen::Vector3d w = aa.angle() * aa.axis();
    const double st = std::sqrt(r.sigma[0] * r.sigma[0] + r.sigma[1] * r.sigma[1] + r.sigma[2] * r.sigma[2]);
    const double sr = deg_to_rad(std::sqrt(r.sigma[3] * r.sigma[3] + r.sigma[4] * r.sigma[4] + r.sigma[5] * r.sigma[5]));
    const double et = (r.T_A_sensor.translation() - truth().translation()).norm();
    CHECK(et < 4 * st);
    CHECK(w.norm() < 4 * sr);
    worst_t = std::max(worst_t, et);
    worst_r = std::max(worst_r, rad_to_deg(w.norm()));
    CHECK(r.rms_mm < 0.02);
  }
  INFO("worst " << worst_t << " mm " << worst_r << " deg");
  CHECK(worst_t < 0.2);
  CHECK(worst_r < 0.05);
}

TEST_CASE("camera-laser: plane errors of the camera dominate", "[calibration][camera_laser]") {
  // A plane error per view (tilt of the normal, shift along it) is shared by all points of the
  // view; the short line (~100 mm) turns it into a pose error the range noise never gives, and
  // linearly: twice the plane error, twice the pose error. 12 views, 10 seeds.
  auto mean_error = [](double deg, double mm) {
    LaserBoardPlan plan;
    plan.views = 12;
    plan.plane_error_deg = deg;
    plan.plane_error_mm = mm;
    double sum_t = 0, sum_r = 0;
    for (std::uint64_t seed = 1; seed <= 10; ++seed) {
      const auto r = calibrate_camera_laser(views_of(simulate_laser_board_views(truth(), plan, seed)));
      sum_t += translation_distance_mm(r.T_A_sensor, truth());
      sum_r += rotation_distance_deg(r.T_A_sensor, truth());
    }
    return std::pair<double, double>{sum_t / 10, sum_r / 10};
  };
  const auto none = mean_error(0, 0), one = mean_error(0.02, 0.05), two = mean_error(0.04, 0.1);
  INFO("mean error: exact planes " << none.first << " mm " << none.second << " deg; 0.02 deg / 0.05 mm "
                                   << one.first << " mm " << one.second << " deg; twice that " << two.first
                                   << " mm " << two.second << " deg");
  CHECK(one.first > 3 * none.first);
  CHECK(two.first / one.first > 1.6);
  CHECK(two.first / one.first < 2.4);
  CHECK(two.second / one.second > 1.6);
  CHECK(two.second / one.second < 2.4);
  // Regression bound (measured 0.6-0.7 mm / 0.15 deg mean at 0.02 deg / 0.05 mm): the cross
  // check of the scanner mount through the camera is good to ~1 mm, not to the sphere's um.
  CHECK(one.first < 1.5);
  CHECK(one.second < 0.4);
}

TEST_CASE("camera-laser: planes carried into the flange frame give T_flange_sensor", "[calibration][camera_laser]") {
  // The robot moves between the views; the camera's plane of each view is carried into that
  // view's flange frame, the laser points stay in the sensor frame: the solver's frame A is the
  // flange and its answer the mount.
  const Eigen::Isometry3d T_base_camera = to_isometry({500, 0, 900, 0, 0, 180});
  const Eigen::Isometry3d T_flange_sensor = to_isometry({1.2, -0.8, 60.5, 90.3, 0.2, -0.4});
  LaserBoardPlan one;
  one.views = 1;
  std::vector<LaserPlaneView> views;
  for (int i = 0; i < 10; ++i) {
    const Eigen::Isometry3d T_base_flange =
        to_isometry({500.0 + 10 * i, -160.0 + 7 * i, 600.0 - 5 * i, 15.0 * i, -10.0 + 3 * i, 170.0 - 4 * i});
    const Eigen::Isometry3d T_camera_sensor = T_base_camera.inverse() * T_base_flange * T_flange_sensor;
    auto v = simulate_laser_board_views(T_camera_sensor, one, static_cast<std::uint64_t>(i + 1)).front().view;
    plane_in_frame(T_base_camera.inverse() * T_base_flange, v.n_A, v.d_A_mm, v.n_A, v.d_A_mm);
    views.push_back(v);
  }
  const auto r = calibrate_camera_laser(views);
  INFO("error " << translation_distance_mm(r.T_A_sensor, T_flange_sensor) << " mm "
                << rotation_distance_deg(r.T_A_sensor, T_flange_sensor) << " deg");
  CHECK(translation_distance_mm(r.T_A_sensor, T_flange_sensor) < 4 * std::sqrt(r.sigma[0] * r.sigma[0] +
                                                                               r.sigma[1] * r.sigma[1] +
                                                                               r.sigma[2] * r.sigma[2]));
  CHECK(translation_distance_mm(r.T_A_sensor, T_flange_sensor) < 0.1);
  CHECK(rotation_distance_deg(r.T_A_sensor, T_flange_sensor) < 0.02);
  // The plane carried there and back is the same plane.
  Eigen::Vector3d n;
  double d = 0;
  const Eigen::Isometry3d T = to_isometry({10, 20, 30, 40, 50, 60});
  plane_in_frame(T, views[0].n_A, views[0].d_A_mm, n, d);
  plane_in_frame(T.inverse(), n, d, n, d);
  CHECK((n - views[0].n_A).norm() < 1e-12);
  CHECK(std::abs(d - views[0].d_A_mm) < 1e-9);
}

TEST_CASE("camera-laser: board sets that do not constrain the pose are refused", "[calibration][camera_laser]") {
  LaserBoardPlan plan;
  const auto sim = views_of(simulate_laser_board_views(truth(), plan, 3));
  CHECK(refusal({sim[0], sim[1], sim[2], sim[3]}).find("at least 5 board views") != std::string::npos);
  // Boards all parallel (no tilt): the rotation about their normal and shifts along the plane
  // are free.
  LaserBoardPlan flat = plan;
  flat.max_tilt_deg = 0;
  const std::string msg = refusal(views_of(simulate_laser_board_views(truth(), flat, 3)));
  INFO(msg);
  CHECK(msg.find("do not constrain") != std::string::npos);
  // Planes of the wrong views: the points are not on them.
  auto swapped = sim;
  for (std::size_t i = 0; i < swapped.size(); ++i) {
    swapped[i].n_A = sim[(i + 1) % sim.size()].n_A;
    swapped[i].d_A_mm = sim[(i + 1) % sim.size()].d_A_mm;
  }
  CHECK(refusal(swapped).find("RMS") != std::string::npos);
  auto bad = sim;
  bad[1].n_A = Eigen::Vector3d(0, 0, 2);
  CHECK_THROWS_AS(calibrate_camera_laser(bad), GeometryError);
  bad = sim;
  bad[2].p_sensor_mm[0].x() = std::nan("");
  CHECK_THROWS_AS(calibrate_camera_laser(bad), GeometryError);
}
