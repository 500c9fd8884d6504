// RealCellDevices against the simulated cell in-process (sim_cell_server: SimRobot as a KRL loop
// program, the Modbus gripper fed by the world, the profile stream fed by the scanner model at
// the robot's actual pose), all over real sockets on free loopback ports. A hand-made scene with
// known pellet tops is the truth for the scan; the cup seals on a standing pellet for the gripper.
#include <catch2/catch.hpp>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/common/error.h"
#include "daemon/devices/real_cell_devices.h"
#include "sim_hal/cell_server/cell_server.h"
#include "sim_hal/world/scene.h"
#include "tests/devices/devices_test_support.h"

using namespace devices_test;

namespace {

struct KnownPellet {
  Eigen::Vector3d center;
  Eigen::Vector3d axis;
  double top_z;  // truth
};

std::vector<KnownPellet> known_pellets(const CellConfig& cell) {
  const double floor = cell.bin.floor_z_mm, r = 0.5 * cell.pellet.diameter_mm, half = 0.5 * cell.pellet.length_mm;
  return {
      {{470, -20, floor + half}, Eigen::Vector3d::UnitZ(), floor + cell.pellet.length_mm},  // standing
      {{530, 18, floor + half}, Eigen::Vector3d::UnitZ(), floor + cell.pellet.length_mm},   // standing
      {{472, 20, floor + r}, Eigen::Vector3d::UnitX(), floor + cell.pellet.diameter_mm},    // lying along x
      {{528, -18, floor + r}, Eigen::Vector3d::UnitY(), floor + cell.pellet.diameter_mm},   // lying along y
  };
}

sim::Scene known_scene(const CellConfig& cell) {
  sim::Scene scene;
  scene.pellet = cell.pellet;
  scene.bin = cell.bin;
  scene.classification = cell.classification;
  int id = 0;
  for (const auto& p : known_pellets(cell)) {
    scene.pellets.push_back(sim::make_pellet_truth(id++, p.center, p.axis, cell.pellet, cell.classification));
  }
  sim::update_exposed_fractions(scene);
  return scene;
}

// The simulated cell and the devices under test wired to it.
struct CellRig {
  explicit CellRig(bool scanner_reachable = true) : cell(sim_cell()) {
    const std::uint16_t rsi_port = free_port(SOCK_DGRAM);
    sim::SimCellSettings settings = sim::settings_from(cell, known_scene(cell), 7);
    settings.rsi_port = rsi_port;
    settings.modbus_port = 0;
    settings.scanner_port = 0;
    settings.rsi_restart_ms = 200;
    settings.realtime_robot = true;
    sim = std::make_unique<sim::SimCellServer>(settings);
    sim->start();
    cell.robot.rsi_port = rsi_port;
    cell.gripper.port = sim->modbus_port();
    cell.scanner.port = scanner_reachable ? sim->scanner_port() : free_port(SOCK_STREAM);
    devices = make_cell_devices(cell, options);
    REQUIRE(wait_until([&] { return devices->status().rsi.driver.state == rsi::RsiState::active; }, 10.0));
  }
  ~CellRig() {
    devices->deactivate();
    sim->stop();
  }
  CellConfig cell;
  DevicesOptions options;
  std::unique_ptr<sim::SimCellServer> sim;
  std::unique_ptr<RealCellDevices> devices;
};

Eigen::Isometry3d cup_down_at(const Eigen::Vector3d& p) {
  Eigen::Isometry3d T = to_isometry(KukaFrame{0, 0, 0, 0, 0, 180});
  T.translation() = p;
  return T;
}

std::vector<Eigen::Vector3d> points_near(const PointCloud& cloud, const KnownPellet& pellet, double radius_mm) {
  std::vector<Eigen::Vector3d> near;
  for (const auto& q : cloud.points_base_mm) {
    const Eigen::Vector3d p = q.cast<double>();
    Eigen::Vector3d d = p - pellet.center;
    d.z() = 0;
    if (pellet.axis.z() < 0.5) d -= d.dot(pellet.axis) * pellet.axis;  // lying: distance from the axis line
    const double along = std::abs((p - pellet.center).dot(pellet.axis));
    if (d.norm() <= radius_mm && (pellet.axis.z() > 0.5 || along <= 0.5 * 16 - 2)) near.push_back(p);
  }
  return near;
}

double highest_band_median_z(std::vector<Eigen::Vector3d> points) {
  std::sort(points.begin(), points.end(), [](const auto& a, const auto& b) { return a.z() > b.z(); });
  const std::size_t band = std::max<std::size_t>(1, points.size() / 10);  // the top 10 %: crest / disc
  return points[band / 2].z();
}

// Mean x of a standing pellet's top disc minus the truth: the timing error times the sweep speed.
double disc_x_error(const PointCloud& cloud, const KnownPellet& pellet) {
  double sum = 0;
  int n = 0;
  for (const auto& q : cloud.points_base_mm) {
    const Eigen::Vector3d p = q.cast<double>();
    // The whole disc (radius 6) inside a wider window, so that the centroid follows the disc.
    if (std::abs(p.z() - pellet.top_z) < 0.3 && (p - pellet.center).head<2>().norm() < 9.0) {
      sum += p.x() - pellet.center.x();
      ++n;
    }
  }
  REQUIRE(n > 100);
  return sum / n;
}

}  // namespace

TEST_CASE("the devices come up against the simulated cell and report their state") {
  CellRig rig;
  REQUIRE(wait_until([&] { return rig.devices->gripper().connected; }, 5.0));
  const DevicesStatus status = rig.devices->status();
  CHECK(status.state == DevicesState::active);
  CHECK(status.rsi.driver.state == rsi::RsiState::active);
  CHECK(status.gripper.state == gripper::GripperLinkState::connected);
  REQUIRE(status.tcp_pose);
  REQUIRE(status.flange_pose);
  // Cup = flange * T_flange_tcp: with the flange at C = 180 the cup sits 150 mm below it.
  CHECK(status.tcp_pose->z_mm == Approx(status.flange_pose->z_mm - 150).margin(1e-6));
}

TEST_CASE("move_linear takes the cup TCP to the goal; tcp_pose agrees with the robot") {
  CellRig rig;
  const Eigen::Isometry3d goal = cup_down_at({520, 10, 300});
  rig.devices->move_linear(goal, 200);
  CHECK(translation_distance_mm(rig.devices->tcp_pose(), goal) <= 0.1);
  const Eigen::Isometry3d robot_cup = to_isometry(rig.sim->flange_pose()) * to_isometry(rig.cell.gripper.T_flange_tcp);
  CHECK(translation_distance_mm(robot_cup, goal) <= 0.1);
  CHECK(rotation_distance_deg(robot_cup, goal) <= 0.05);
  CHECK_THROWS_AS(rig.devices->move_linear(cup_down_at({520, 10, -100}), 100), LimitError);
  // The limits are on the flange; the message names the cup goal and the flange pose it means.
  CHECK_THROWS_WITH(rig.devices->move_linear(cup_down_at({520, 10, -100}), 100),
                    Catch::Contains("workspace") && Catch::Contains("cup goal X 520.0") && Catch::Contains("flange X 440.0"));
}

TEST_CASE("the cup seals on a standing pellet: vacuum ok and part present, released on blow-off") {
  CellRig rig;
  REQUIRE(wait_until([&] { return rig.devices->gripper().connected; }, 5.0));
  const KnownPellet standing = known_pellets(rig.cell)[0];
  const Eigen::Vector3d top(standing.center.x(), standing.center.y(), standing.top_z);
  rig.devices->move_linear(cup_down_at(top + Eigen::Vector3d(0, 0, 30)), 200);
  CHECK_FALSE(rig.devices->set_vacuum(true).vacuum_ok);  // nothing under the cup yet
  CHECK_FALSE(rig.devices->wait_vacuum_ok(100));
  rig.devices->move_linear(cup_down_at(top), 20);
  CHECK(rig.devices->wait_vacuum_ok(rig.cell.picking.vacuum_timeout_ms));
  rig.devices->move_linear(cup_down_at(top + Eigen::Vector3d(0, 0, 40)), 50);
  const cell::GripperReading held = rig.devices->gripper();
  CHECK(held.part_present);
  CHECK(held.vacuum_mbar >= rig.cell.gripper.vacuum_ok_mbar);
  rig.devices->set_vacuum(false);
  rig.devices->blow_off();
  CHECK(wait_until([&] { return !rig.devices->gripper().part_present; }, 2.0));
}

TEST_CASE("a scan of the known scene: pellet tops at their true heights, floor removed") {
  CellRig rig;
  RealCellDevices& devices = *rig.devices;
  const RawScan raw = devices.scanner().record(0);
  const cell::ScanData scan = devices.scanner().assemble(raw);
  INFO("profiles " << scan.report.profiles_in << ", used " << scan.report.profiles_used << ", points " << scan.report.points_out);
  CHECK(scan.report.profiles_used > 0.9 * static_cast<double>(scan.report.profiles_in));
  // Lost profiles are only those the simulated scanner missed or the stream dropped.
  const sim::SimCellStats stats = rig.sim->stats();
  CHECK(scan.report.lost_profiles <= stats.profiles_missed + stats.profiles_gapped + stats.profiles_dropped);
  for (const KnownPellet& pellet : known_pellets(rig.cell)) {
    const auto near = points_near(scan.cloud, pellet, pellet.axis.z() > 0.5 ? 5.0 : 2.0);
    REQUIRE(near.size() > 100);
    std::printf("pass 0: pellet top truth %.2f mm, measured %.3f mm (%zu points)\n", pellet.top_z,
                highest_band_median_z(near), near.size());
    CHECK(highest_band_median_z(near) == Approx(pellet.top_z).margin(0.3));
  }
  const auto below_floor = std::count_if(scan.cloud.points_base_mm.begin(), scan.cloud.points_base_mm.end(), [&](const auto& p) {
    return p.z() < rig.cell.bin.floor_z_mm + rig.cell.bin.floor_removal_mm;
  });
  CHECK(below_floor == 0);
}

TEST_CASE("timing residual between profile and RSI stamps: forward and reverse sweeps of the discs") {
  // A standing pellet's top disc, mean x against the truth: a timing error t moves it by v * t
  // along the sweep; a geometric bias b does not change sign with the direction. So
  // forward = b + v t, reverse = b - v t. First prove the measure sees timing at all
  // (re-assembled with +-2 ms more offset), then read t and correct it.
  CellRig rig;
  BinScanner& scanner = rig.devices->scanner();
  const RawScan forward = scanner.record(0);
  const RawScan reverse = scanner.record(0, true);
  const auto disc_error = [&](const RawScan& raw, std::int64_t extra_offset_ns) {
    AssemblyOptions options = scanner.assembly_options();
    options.time_offset_ns += extra_offset_ns;
    const ScanResult result = assemble_scan(raw.profiles, raw.flange_poses, options);
    double sum = 0;
    int n = 0;
    for (const KnownPellet& pellet : known_pellets(rig.cell)) {
      if (pellet.axis.z() > 0.5) sum += disc_x_error(result.cloud, pellet), ++n;
    }
    return sum / n;
  };
  const double v = forward.sweep.speed_mm_s;
  CHECK(disc_error(forward, 2'000'000) - disc_error(forward, -2'000'000) == Approx(v * 4e-3).margin(0.1));
  const double fwd = disc_error(forward, 0), rev = disc_error(reverse, 0);
  const double residual_ms = (fwd - rev) / (2 * v) * 1e3;
  const double bias_mm = 0.5 * (fwd + rev);
  const auto correction_ns = -std::llround(residual_ms * 1e6);
  const double fwd_after = disc_error(forward, correction_ns), rev_after = disc_error(reverse, correction_ns);
  std::printf("scan timing at %.0f mm/s, scanner.time_offset_ms %+.2f: disc x error forward %+.3f mm, reverse %+.3f mm "
              "-> residual %+.3f ms, bias %+.3f mm; corrected by %+.3f ms: forward %+.3f, reverse %+.3f mm\n",
              v, rig.cell.scanner.time_offset_ms, fwd, rev, residual_ms, bias_mm, -residual_ms, fwd_after, rev_after);
  // The cell's calibration leaves only the per-sweep phase noise of the sim (+-1 ms, see below).
  CHECK(std::abs(residual_ms) < 1.5);
  CHECK(std::abs(fwd_after - rev_after) < 0.05);
  // Not zero: each sweep has its own phase between the sim's 2 ms capture and 4 ms robot ticks
  // (the capture takes the pose of the last tick), worth up to +-1 ms, +-0.1 mm at 100 mm/s.
  CHECK(std::abs(bias_mm) < 0.2);
}

TEST_CASE("scanner.time_offset_ms plus DevicesOptions.scan_time_offset_ms reach the scan assembly") {
  const CellConfig cell = sim_cell();
  DevicesOptions options;
  options.activate = false;
  options.scan_time_offset_ms = -3.25;
  CellConfig offline = cell;
  offline.robot.rsi_port = 0;
  auto devices = make_cell_devices(offline, options);
  CHECK(devices->scanner().assembly_options().time_offset_ns ==
        std::llround(cell.scanner.time_offset_ms * 1e6) - 3'250'000);
  CHECK(devices->status().state == DevicesState::inactive);
  CHECK_THROWS_AS(devices->move_linear(cup_down_at({500, 0, 300}), 100), DeviceError);
}

TEST_CASE("a recovery pass (tilted sensor) sees the same pellet tops") {
  CellRig rig;
  const cell::ScanData scan = rig.devices->scan_bin(1);
  for (const KnownPellet& pellet : known_pellets(rig.cell)) {
    const auto near = points_near(scan.cloud, pellet, pellet.axis.z() > 0.5 ? 5.0 : 2.0);
    REQUIRE(near.size() > 50);
    CHECK(highest_band_median_z(near) == Approx(pellet.top_z).margin(0.3));
  }
  CHECK(rig.devices->status().scans == 1);
}

TEST_CASE("a scan without a reachable scanner is a DeviceError naming the scanner, and the robot still moves") {
  CellRig rig(false);
  try {
    (void)rig.devices->scan_bin(0);
    FAIL("a scan without profiles returned");
  } catch (const DeviceError& e) {
    CHECK_THAT(e.what(), Catch::Contains("scanner"));
  }
  CHECK(rig.devices->status().scanner.state != scanner::ScannerState::acquiring);
  rig.devices->move_linear(cup_down_at({500, 0, 300}), 200);
  CHECK(translation_distance_mm(rig.devices->tcp_pose(), cup_down_at({500, 0, 300})) <= 0.1);
}
