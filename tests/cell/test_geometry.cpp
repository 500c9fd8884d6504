// Pose helpers of the pick sequence against hand-computed truth.
#include <catch2/catch.hpp>
#include <cmath>

#include "core/cell/cell_geometry.h"
#include "core/config/config_loader.h"
#include "core/geometry/kuka.h"

using namespace pelletcell;
using namespace pelletcell::cell;

TEST_CASE("the cup on a face points against the approach, turned as little as possible", "[cell][geometry]") {
  const Eigen::Matrix3d R_down = to_isometry(KukaFrame{0, 0, 0, 30, 0, 180}).linear();  // A 30: heading
  const Eigen::Vector3d approach = Eigen::Vector3d(0, std::sin(0.3), std::cos(0.3));
  const Eigen::Isometry3d T = cup_on_face({1, 2, 3}, approach, R_down);
  CHECK(T.linear().col(2).isApprox(-approach, 1e-12));
  CHECK(T.translation() == Eigen::Vector3d(1, 2, 3));
  CHECK((T.linear().transpose() * T.linear()).isIdentity(1e-12));
  // The turn is exactly the tilt between the two cup axes (0.3 rad), nothing about the axis.
  CHECK(rotation_angle_deg(R_down, T.linear()) == Approx(0.3 * 180 / M_PI).epsilon(1e-9));
}

TEST_CASE("retry points differ, stay on the face plane and alternate sides", "[cell][geometry]") {
  Detection lying;
  lying.pose.center_mm = {500, 0, 106};
  lying.pose.axis = Eigen::Vector3d::UnitX();
  PickCandidate mantle;
  mantle.pick_point_mm = {500, 0, 112};
  mantle.approach = Eigen::Vector3d::UnitZ();
  mantle.on_cap = false;
  const auto points = attempt_points(mantle, lying, 5, 1.5);
  REQUIRE(points.size() == 5);
  CHECK(points[0] == mantle.pick_point_mm);
  CHECK(points[1].isApprox(Eigen::Vector3d(501.5, 0, 112)));  // along the pellet axis
  CHECK(points[2].isApprox(Eigen::Vector3d(498.5, 0, 112)));
  CHECK(points[3].isApprox(Eigen::Vector3d(503, 0, 112)));
  for (std::size_t i = 0; i < points.size(); ++i)
    for (std::size_t j = i + 1; j < points.size(); ++j) CHECK((points[i] - points[j]).norm() >= 1.5 - 1e-9);

  PickCandidate cap;
  cap.pick_point_mm = {480, 0, 116};
  cap.approach = Eigen::Vector3d(0, 0, 1);
  cap.on_cap = true;
  for (const Eigen::Vector3d& p : attempt_points(cap, lying, 3, 1.5)) {
    CHECK((p - cap.pick_point_mm).dot(cap.approach) == Approx(0).margin(1e-12));
  }
}

TEST_CASE("a held part is put upright over the mouth, its bottom at the release height", "[cell][geometry]") {
  const Eigen::Vector3d mouth(700, 12, 180);
  SECTION("cap pick: the cup points straight down") {
    Eigen::Isometry3d T_pick = to_isometry(KukaFrame{480, 0, 116, 10, 8, 180});  // cup 8 deg off vertical
    const Eigen::Vector3d axis = -T_pick.linear().col(2);                      // pellet axis along the cup
    const HeldPart part = held_part(T_pick, T_pick.translation() - 8 * axis, axis);
    CHECK(part.center_tcp_mm.isApprox(Eigen::Vector3d(0, 0, 8), 1e-9));
    const Eigen::Isometry3d T = release_pose(part, T_pick.linear(), mouth, 16, 5);
    CHECK(T.linear().col(2).isApprox(-Eigen::Vector3d::UnitZ(), 1e-9));
    CHECK(T.translation().isApprox(Eigen::Vector3d(700, 12, 180 + 5 + 16), 1e-9));
  }
  SECTION("mantle pick: the pellet axis turned vertical, its centre on the tube axis") {
    const Eigen::Isometry3d T_pick = to_isometry(KukaFrame{520, 0, 112, 0, 0, 180});  // cup down on a lying pellet
    const HeldPart part = held_part(T_pick, {520, 0, 106}, Eigen::Vector3d::UnitX());
    const Eigen::Isometry3d T = release_pose(part, T_pick.linear(), mouth, 16, 5);
    const Eigen::Vector3d centre = T * part.center_tcp_mm;
    const Eigen::Vector3d axis = T.linear() * part.axis_tcp;
    CHECK(std::abs(axis.z()) == Approx(1).epsilon(1e-12));
    CHECK(centre.isApprox(Eigen::Vector3d(700, 12, 180 + 5 + 8), 1e-9));
    CHECK(rotation_angle_deg(T_pick.linear(), T.linear()) == Approx(90).epsilon(1e-9));
  }
}

TEST_CASE("the upright release is chosen inside the workspace and the correction limits", "[cell][geometry]") {
  CellConfig config = load_cell_config(PELLETCELL_SOURCE_DIR "/config/sim-cell.yaml");
  const Reach reach = reach_from_config(config);
  const Eigen::Vector3d mouth = config.tubes.mouths_base_mm[0];
  const Eigen::Matrix3d R_start = (reach.T_base_flange_rsi_start * reach.T_flange_tcp).linear();
  int naive_unreachable = 0;
  for (int heading_deg = 0; heading_deg < 360; heading_deg += 15) {
    INFO("pellet axis heading " << heading_deg << " deg");
    const double h = heading_deg * M_PI / 180.0;
    const Eigen::Vector3d pellet_axis(std::cos(h), std::sin(h), 0);
    // Cup down on the lying pellet, turned about its axis so that tipping upright avoids B = 90.
    const Eigen::Isometry3d T_pick = cup_for_pick({520, 0, 112}, Eigen::Vector3d::UnitZ(), pellet_axis, R_start, R_start);
    CHECK(T_pick.linear().col(2).isApprox(-Eigen::Vector3d::UnitZ(), 1e-9));
    const HeldPart part = held_part(T_pick, {520, 0, 106}, pellet_axis);
    const std::optional<Eigen::Isometry3d> T = reachable_release_pose(part, T_pick.linear(), mouth, 16, 5, 300, reach);
    REQUIRE(T.has_value());
    CHECK(unreachable_because(*T, reach).empty());
    const Eigen::Vector3d axis = T->linear() * part.axis_tcp;
    CHECK(std::abs(axis.z()) == Approx(1).epsilon(1e-9));
    CHECK((*T * part.center_tcp_mm).head<2>().isApprox(mouth.head<2>(), 1e-9));
    Eigen::Isometry3d T_above = *T;
    T_above.translation().z() = 300;
    CHECK(unreachable_because(T_above, reach).empty());
    const KukaFrame correction = to_kuka(T_above * reach.T_flange_tcp.inverse() * reach.T_base_flange_rsi_start.inverse());
    CHECK(std::abs(correction.b_deg) < 45);  // a turn about base x, far from the singularity
    // The plain nearest rotation (flange 150 mm behind the cup, wherever that falls).
    naive_unreachable += !unreachable_because(release_pose(part, T_pick.linear(), mouth, 16, 5), reach).empty();

    Reach tight = reach;
    tight.max_correction_deg = 60;  // a 90 deg turn upright cannot meet it
    CHECK_FALSE(reachable_release_pose(part, T_pick.linear(), mouth, 16, 5, 300, tight).has_value());
    CHECK_THAT(unreachable_because(*T, tight), Catch::Contains("robot.max_correction_angle 60"));
  }
  CHECK(naive_unreachable > 0);  // the choice matters for some headings
}
