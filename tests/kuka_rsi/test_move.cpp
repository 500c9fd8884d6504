// rsi-move's engine against the simulated robot: the TCP reaches the target, the correction the
// controller received is smooth (step, speed and acceleration measured from the sim's record),
// and targets or speeds beyond the limits are refused before anything moves.
#include <catch2/catch.hpp>

#include <cmath>

#include "core/common/error.h"
#include "core/motion/correction.h"
#include "hal/kuka_rsi/rsi_move.h"
#include "tests/kuka_rsi/rsi_test_support.h"

using namespace rsi_test;

namespace {

RobotSpec test_robot() {
  RobotSpec robot;
  robot.workspace = {300, -300, 100, 800, 300, 700};  // around the sim's start pose 500, 0, 500
  return robot;
}

RsiMoveRequest request_for(const KukaFrame& offset) {
  RsiMoveRequest request;
  request.robot = test_robot();
  request.driver = driver_settings();
  request.offset = offset;
  request.speed_mm_s = 100;
  request.accel_mm_s2 = 500;
  request.hold_s = 0.2;
  request.timeout_s = 20;
  return request;
}

struct Motion {
  double max_step_mm = 0, max_speed_mm_s = 0, max_accel_mm_s2 = 0, max_angular_speed_deg_s = 0;
};

// Finite differences of the correction the controller applied, skipping the neighbourhood of
// late cycles (there the controller holds the last value by design, HOLDON=1).
Motion measure(const std::vector<SimCycleRecord>& record, double dt) {
  Motion m;
  for (std::size_t i = 2; i < record.size(); ++i) {
    if (!record[i].reply_in_time || !record[i - 1].reply_in_time || !record[i - 2].reply_in_time) continue;
    Eigen::Vector3d p[3];
    for (int j = 0; j < 3; ++j) {
      const auto& c = record[i - 2 + static_cast<std::size_t>(j)].correction;
      p[j] = Eigen::Vector3d(c[0], c[1], c[2]);
    }
    const double step = (p[2] - p[1]).norm();
    m.max_step_mm = std::max(m.max_step_mm, step);
    m.max_speed_mm_s = std::max(m.max_speed_mm_s, step / dt);
    m.max_accel_mm_s2 = std::max(m.max_accel_mm_s2, (p[2] - 2 * p[1] + p[0]).norm() / (dt * dt));
    const auto& a = record[i - 1].correction;
    const auto& b = record[i].correction;
    const double angle = rotation_distance_deg(to_isometry({0, 0, 0, a[3], a[4], a[5]}), to_isometry({0, 0, 0, b[3], b[4], b[5]}));
    m.max_angular_speed_deg_s = std::max(m.max_angular_speed_deg_s, angle / dt);
  }
  return m;
}

}  // namespace

TEST_CASE("a move reaches its target smoothly and within the limits") {
  const KukaFrame offset{40, -25, 15, 5, 0, -3};
  auto request = request_for(offset);
  request.stop_cycles = 5;
  std::unique_ptr<SimRobot> robot;
  RsiMoveResult result;
  try {
    result = run_rsi_move(request, [&](std::uint16_t port) {
      robot = std::make_unique<SimRobot>(robot_config(port));
      robot->start();
    });
  } catch (const Error& e) {
    FAIL(e.what() << "; robot: " << (robot ? to_string(robot->counters().stop_reason) : "none"));
  }
  REQUIRE(robot);
  REQUIRE(wait_until([&] { return !robot->running(); }, 2.0));
  CHECK(robot->counters().stop_reason == SimStopReason::stop_requested);

  // Truth: the simulated TCP against the composition rule of core/motion/correction.h.
  const auto T_target = apply_correction(to_isometry(SimRobotConfig{}.start_pose), offset);
  const auto T_tcp = to_isometry(robot->tcp_pose());
  CHECK(translation_distance_mm(T_tcp, T_target) <= 0.05);
  CHECK(rotation_distance_deg(T_tcp, T_target) <= 0.01);
  CHECK(result.final_error_mm <= 0.05);
  CHECK(result.cycles > 100);
  CHECK(result.reply_latency.count > 0);

  const Motion m = measure(robot->record(), 0.004);
  const double quantum = 1e-4;  // corrections travel with 4 decimals
  CHECK(m.max_step_mm <= 100 * 0.004 + 2 * quantum);
  CHECK(m.max_speed_mm_s <= 100 * (1 + 1e-3) + 2 * quantum / 0.004);
  CHECK(m.max_accel_mm_s2 <= 500 * (1 + 1e-3) + 4 * quantum / (0.004 * 0.004));
  CHECK(m.max_angular_speed_deg_s <= 45 * (1 + 1e-3) + 0.05);
  CHECK(m.max_speed_mm_s >= 20);  // it did move at a real speed (not a trivially smooth no-op)
}

TEST_CASE("targets and speeds beyond the limits are refused, not clipped") {
  std::unique_ptr<SimRobot> robot;
  const auto start_robot = [&](std::uint16_t port) {
    robot = std::make_unique<SimRobot>(robot_config(port));
    robot->start();
  };
  SECTION("outside the workspace") {
    CHECK_THROWS_AS(run_rsi_move(request_for({0, 0, 250, 0, 0, 0}), start_robot), LimitError);
  }
  SECTION("beyond the total correction angle") {
    CHECK_THROWS_AS(run_rsi_move(request_for({0, 0, 0, 70, 0, 0}), start_robot), LimitError);
  }
  SECTION("faster than the robot's limit") {
    auto request = request_for({10, 0, 0, 0, 0, 0});
    request.speed_mm_s = 1000;
    CHECK_THROWS_AS(run_rsi_move(request, start_robot), LimitError);
  }
  if (robot) {
    for (const auto& r : robot->record()) CHECK(r.correction == Six{});  // nothing moved
  }
}

TEST_CASE("a robot that stops mid-move ends it with the cause") {
  auto request = request_for({100, 0, 0, 0, 0, 0});
  request.driver.link_lost_cycles = 5;
  std::unique_ptr<SimRobot> robot;
  std::thread estop;
  try {
    run_rsi_move(request, [&](std::uint16_t port) {
      robot = std::make_unique<SimRobot>(robot_config(port));
      robot->start();
      estop = std::thread([&] {
        wait_cycles(*robot, 100);
        robot->stop();
      });
    });
    FAIL("the move should have failed");
  } catch (const DeviceError& e) {
    CHECK_THAT(e.what(), Catch::Contains("link lost"));
  }
  estop.join();
}

TEST_CASE("late and lost cycles during a move delay it but never make the correction jump") {
  auto request = request_for({60, 0, 0, 0, 0, 0});
  request.stop_cycles = 5;
  std::unique_ptr<SimRobot> robot;
  std::thread faults;
  std::atomic<int> injected{0};
  RsiMoveResult result;
  result = run_rsi_move(request, [&](std::uint16_t port) {
    robot = std::make_unique<SimRobot>(robot_config(port));
    robot->start();
    // While the TCP is at speed: replies lost on the way back (the robot holds the last
    // correction and reports Delay), telegrams lost on the way in, telegrams past their cycle.
    faults = std::thread([&] {
      wait_cycles(*robot, 80);
      for (int i = 0; i < 4 && robot->running(); ++i) {
        robot->inject(SimFault::drop_reply, 1 + i % 2);
        wait_cycles(*robot, 15);
        robot->inject(SimFault::drop_telegram, 1);
        wait_cycles(*robot, 15);
        robot->inject(SimFault::delay_telegram, 1, 5000);
        wait_cycles(*robot, 15);
        injected += 3;
      }
    });
  });
  faults.join();
  REQUIRE(robot);
  REQUIRE(injected.load() == 12);
  CHECK(result.final_error_mm <= 0.05);
  const auto record = robot->record();
  std::size_t late = 0;
  double max_step_mm = 0;
  for (std::size_t i = 1; i < record.size(); ++i) {  // every cycle, late ones included
    late += record[i].reply_in_time ? 0 : 1;
    const auto& a = record[i - 1].correction;
    const auto& b = record[i].correction;
    max_step_mm = std::max(max_step_mm, Eigen::Vector3d(b[0] - a[0], b[1] - a[1], b[2] - a[2]).norm());
  }
  CHECK(late >= 12);
  // One cycle's worth at 100 mm/s (+ the 4-decimal quantum), as in the fault-free move.
  CHECK(max_step_mm <= 100 * 0.004 + 2e-4);
  CHECK(max_step_mm >= 0.3);  // it was at speed when the faults hit
}
