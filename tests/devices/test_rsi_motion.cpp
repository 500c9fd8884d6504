// RsiMotion against the simulated robot over real UDP: goals reached (the robot's own pose within
// the 0.1 mm / 0.05 deg tolerance), refusals before motion, stop, session restarts, link loss.
#include <catch2/catch.hpp>

#include <future>

#include "core/common/error.h"
#include "tests/devices/devices_test_support.h"

using namespace devices_test;

namespace {

void check_at(const RobotRig& rig, const Eigen::Isometry3d& T_goal) {
  CHECK(translation_distance_mm(rig.robot_pose(), T_goal) <= 0.1);
  CHECK(rotation_distance_deg(rig.robot_pose(), T_goal) <= 0.05);
}

}  // namespace

TEST_CASE("move_linear reaches each goal: the robot stands within tolerance") {
  const CellConfig cell = sim_cell();
  RobotRig rig(cell.robot);
  const Eigen::Isometry3d goals[] = {flange(520, 30, 450), flange(470, -25, 480, 8, -3, 175), flange(500, 0, 500)};
  for (const auto& goal : goals) {
    rig.motion.move_linear(goal, 200);
    check_at(rig, goal);
    const auto latest = rig.motion.latest_flange_pose();
    REQUIRE(latest);
    CHECK(translation_distance_mm(latest->T, goal) <= 0.1);
  }
  CHECK(rig.motion.status().counters.moves == 3);
  CHECK(rig.motion.status().counters.streamers_built == 1);
  CHECK(rig.sim_robot->counters().clamped_cycles == 0);
}

TEST_CASE("a goal outside the workspace or a zero speed is refused without moving") {
  const CellConfig cell = sim_cell();
  RobotRig rig(cell.robot);
  rig.motion.move_linear(flange(510, 10, 490), 200);
  const Eigen::Isometry3d before = rig.robot_pose();
  CHECK_THROWS_AS(rig.motion.move_linear(flange(510, 10, cell.robot.workspace.z_max_mm + 50), 100), LimitError);
  CHECK_THROWS_AS(rig.motion.move_linear(flange(510, 10, 480, 0, 0, 60), 100), LimitError);  // 120 deg > 100 deg correction
  CHECK_THROWS_AS(rig.motion.move_linear(flange(520, 10, 490), 0), LimitError);
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  CHECK(translation_distance_mm(rig.robot_pose(), before) < 1e-6);
  CHECK(rig.motion.status().counters.moves_refused == 3);
  rig.motion.move_linear(flange(520, 10, 490), 100);  // and the next good goal is reached
  check_at(rig, flange(520, 10, 490));
}

TEST_CASE("the speed of a move is capped by the request") {
  const CellConfig cell = sim_cell();
  RobotRig rig(cell.robot);
  rig.motion.move_linear(flange(600, 0, 500), 50);
  // The robot's own record of the setpoints it was given, over cycles answered in time.
  const auto record = rig.sim_robot->record();
  double max_speed = 0;
  for (std::size_t i = 1; i < record.size(); ++i) {
    if (!record[i].reply_in_time || !record[i - 1].reply_in_time) continue;
    const auto& a = record[i - 1].setpoint;
    const auto& b = record[i].setpoint;
    max_speed = std::max(max_speed, Eigen::Vector3d(b[0] - a[0], b[1] - a[1], b[2] - a[2]).norm() / 0.004);
  }
  CHECK(max_speed <= 50 * 1.001);
  CHECK(max_speed >= 45);
}

TEST_CASE("stop_motion interrupts a move: MotionInterrupted, the robot decelerates and stands") {
  const CellConfig cell = sim_cell();
  RobotRig rig(cell.robot);
  const Eigen::Isometry3d start = rig.robot_pose();
  const Eigen::Isometry3d goal = flange(700, 0, 500);
  auto move = std::async(std::launch::async, [&] { rig.motion.move_linear(goal, 50); });
  REQUIRE(wait_until([&] { return translation_distance_mm(rig.robot_pose(), start) > 20; }, 5.0));
  rig.motion.stop_motion();
  CHECK_THROWS_AS(move.get(), MotionInterrupted);
  const Eigen::Isometry3d stopped = rig.robot_pose();
  CHECK(translation_distance_mm(stopped, goal) > 100);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  CHECK(translation_distance_mm(rig.robot_pose(), stopped) < 1e-6);
  CHECK(rig.motion.status().counters.moves_interrupted == 1);
  CHECK(rig.sim_robot->counters().clamped_cycles == 0);
  rig.motion.move_linear(flange(500, 0, 480), 200);  // the next move starts from where it stopped
  check_at(rig, flange(500, 0, 480));
  rig.motion.stop_motion();  // a stop at rest is not carried over into the next move
  rig.motion.move_linear(flange(510, 5, 480), 200);
  check_at(rig, flange(510, 5, 480));
}

TEST_CASE("a session restart between moves: the robot takes the way back, the restart is reported once") {
  const CellConfig cell = sim_cell();
  RobotRig rig(cell.robot);
  rig.motion.move_linear(flange(560, 40, 460, 0, 10, 180), 200);
  rig.restart_session();
  // The KRL program took the robot back to robot.rsi_start before RSI_ON.
  REQUIRE(wait_until([&] { return rig.motion.status().ready_session == 2; }, 10.0));
  check_at(rig, to_isometry(cell.robot.rsi_start));
  CHECK(rig.sim_robot->counters().return_cycles > 0);
  // The caller's step no longer starts where it thinks: one DeviceError naming the restart.
  try {
    rig.motion.move_linear(flange(450, -40, 520, -5, 0, 180), 200);
    FAIL("a move after an unnoticed session restart went ahead");
  } catch (const DeviceError& e) {
    CHECK_THAT(e.what(), Catch::Contains("restarted between moves"));
  }
  rig.motion.move_linear(flange(450, -40, 520, -5, 0, 180), 200);
  check_at(rig, flange(450, -40, 520, -5, 0, 180));
  CHECK(rig.motion.status().counters.streamers_built == 2);
  CHECK(rig.sim_robot->counters().clamped_cycles == 0);
}

TEST_CASE("a session restart during a move is a DeviceError naming it; the next move works") {
  const CellConfig cell = sim_cell();
  RobotRig rig(cell.robot);
  const Eigen::Isometry3d start = rig.robot_pose();
  auto move = std::async(std::launch::async, [&] { rig.motion.move_linear(flange(700, 0, 500), 50); });
  REQUIRE(wait_until([&] { return translation_distance_mm(rig.robot_pose(), start) > 10; }, 5.0));
  rig.restart_session_where_it_stands();  // faster than link loss: only without the way back
  try {
    move.get();
    FAIL("the move returned although its session ended");
  } catch (const MotionInterrupted&) {
    FAIL("a restart is not a stop");
  } catch (const DeviceError& e) {
    CHECK_THAT(e.what(), Catch::Contains("session restarted"));
  }
  rig.restart_session();
  REQUIRE(wait_until([&] { return rig.motion.status().ready_session == 3; }, 10.0));
  rig.motion.move_linear(flange(520, 0, 500), 200);  // the failed move reported the restart
  check_at(rig, flange(520, 0, 500));
}

TEST_CASE("RSI silence during a move is a DeviceError naming the lost link; afterwards moves work") {
  const CellConfig cell = sim_cell();
  RobotRig rig(cell.robot);
  const Eigen::Isometry3d start = rig.robot_pose();
  auto move = std::async(std::launch::async, [&] { rig.motion.move_linear(flange(650, 0, 500), 50); });
  REQUIRE(wait_until([&] { return translation_distance_mm(rig.robot_pose(), start) > 10; }, 5.0));
  // 260 ms: past link_lost_cycles (200 ms), so the link is lost; inside the robot's Timeout (100
  // cycles) even with a ~100 ms vCPU stop on top, so the session survives.
  rig.sim_robot->inject(sim::SimFault::silence, 65);
  try {
    move.get();
    FAIL("the move returned although the robot went silent");
  } catch (const DeviceError& e) {
    CHECK_THAT(e.what(), Catch::Contains("link lost"));
  }
  REQUIRE(wait_until([&] { return rig.motion.status().driver.state == rsi::RsiState::active; }));
  rig.motion.move_linear(flange(520, 0, 480), 200);
  check_at(rig, flange(520, 0, 480));
}

TEST_CASE("without a robot a move fails with a DeviceError, not a hang") {
  const CellConfig cell = sim_cell();
  RsiMotion motion;
  RsiMotionSettings settings = motion_settings(cell.robot);
  settings.robot_wait_s = 0.3;
  motion.configure(settings);
  motion.activate();
  CHECK_THROWS_AS(motion.move_linear(flange(520, 0, 480), 100), DeviceError);
  motion.deactivate();
}

TEST_CASE("a reply that missed its cycle is resent, not skipped: no double step reaches the robot") {
  const CellConfig cell = sim_cell();
  RobotRig rig(cell.robot);
  std::atomic<bool> moving{true};
  std::thread faults([&] {
    // While the TCP is at speed: replies lost on the way back (the robot holds the last
    // correction and reports Delay on the next telegram).
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    for (int i = 0; i < 8 && moving.load(); ++i) {
      rig.sim_robot->inject(sim::SimFault::drop_reply, 1 + i % 3);
      std::this_thread::sleep_for(std::chrono::milliseconds(60));
    }
  });
  rig.motion.move_linear(flange(620, 40, 460), 240);
  moving = false;
  faults.join();
  check_at(rig, flange(620, 40, 460));
  const auto record = rig.sim_robot->record();
  std::size_t late = 0;
  double max_step_mm = 0;
  for (std::size_t i = 1; i < record.size(); ++i) {
    late += record[i].reply_in_time ? 0 : 1;
    const auto& a = record[i - 1].correction;
    const auto& b = record[i].correction;
    max_step_mm = std::max(max_step_mm, Eigen::Vector3d(b[0] - a[0], b[1] - a[1], b[2] - a[2]).norm());
  }
  CHECK(late >= 8);
  CHECK(max_step_mm <= 240 * 0.004 + 2e-4);  // one cycle's worth at the move's speed
  CHECK(rig.sim_robot->counters().stop_reason == sim::SimStopReason::none);
}
