// Where RSI sessions start and which ones RsiMotion moves in (docs/daemon.md, "Where an RSI
// session starts"): the simulated robot's KRL way back to robot.rsi_start, the session-start
// check, a session that was running before the daemon heard it (held, ended, never stepped), and
// a session that dies before any motion (waited out). Real UDP against the simulated robot.
#include <catch2/catch.hpp>

#include <future>
#include <mutex>

#include "core/common/error.h"
#include "tests/devices/devices_test_support.h"

using namespace devices_test;

namespace {

void check_at(const RobotRig& rig, const Eigen::Isometry3d& T_goal) {
  CHECK(translation_distance_mm(rig.robot_pose(), T_goal) <= 0.1);
  CHECK(rotation_distance_deg(rig.robot_pose(), T_goal) <= 0.05);
}

Eigen::Isometry3d cup_of(const Eigen::Isometry3d& T_base_flange, const rsi::RsiReturnPath& r) {
  return T_base_flange * to_isometry(r.T_flange_tcp);
}

// What pelletcell-sim's supervisor does: a session that ended is followed by the next one
// pause_ms later (the KRL loop: the way back, then RSI_ON); the stop reason of each is kept.
// The pause outlasts link_lost_cycles (200 ms) on its own, as RobotRig::restart_session's does.
struct Supervisor {
  Supervisor(sim::SimRobot& robot, int pause_ms = 300) : robot_(robot) {
    thread_ = std::thread([this, pause_ms] {
      std::uint64_t ipoc = 50'000'000;
      while (!quit_.load()) {
        if (!robot_.running()) {
          {
            std::lock_guard lock(mutex_);
            ended_.push_back(robot_.counters().stop_reason);
          }
          std::this_thread::sleep_for(std::chrono::milliseconds(pause_ms));
          ipoc += 10'000'000;
          if (!quit_.load()) robot_.start(ipoc);
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
      }
    });
  }
  ~Supervisor() {
    quit_ = true;
    thread_.join();
  }
  std::vector<sim::SimStopReason> ended() const {
    std::lock_guard lock(mutex_);
    return ended_;
  }

 private:
  sim::SimRobot& robot_;
  std::atomic<bool> quit_{false};
  mutable std::mutex mutex_;
  std::vector<sim::SimStopReason> ended_;
  std::thread thread_;
};

}  // namespace

TEST_CASE("the simulated KRL way back: out along the cup axis, up to the safe height, over to robot.rsi_start") {
  const CellConfig cell = sim_cell();
  RobotRig rig(cell.robot);
  const rsi::RsiReturnPath r = return_path_for(cell.robot);
  const Eigen::Isometry3d T_low = flange(560, 30, 390, 0, 20, 180);  // cup tilted 20 deg, below the safe height
  rig.motion.move_linear(T_low, 200);
  const Eigen::Isometry3d cup0 = cup_of(rig.robot_pose(), r);
  REQUIRE(cup0.translation().z() < r.safe_z_mm - 20);
  const Eigen::Vector3d out = -cup0.linear().col(2);  // back out along the cup axis
  REQUIRE(out.z() > 0);

  std::vector<Eigen::Isometry3d> cups;
  std::atomic<bool> sampling{true};
  std::thread sampler([&] {
    while (sampling.load()) {
      cups.push_back(cup_of(rig.robot_pose(), r));
      std::this_thread::sleep_for(std::chrono::microseconds(500));
    }
  });
  rig.restart_session();
  REQUIRE(wait_until([&] { return rig.motion.status().ready_session == 2; }, 15.0));
  sampling = false;
  sampler.join();

  // The cup never goes down; on its first retract_mm it stays on its own axis; once at the safe
  // height it stays at or above it; it ends at the start pose exactly.
  double max_off_axis_mm = 0, min_z_after_safe = 1e9, max_drop_mm = 0;
  bool reached_safe = false;
  for (std::size_t i = 0; i < cups.size(); ++i) {
    const Eigen::Vector3d d = cups[i].translation() - cup0.translation();
    const double along = d.dot(out);
    if (along < r.retract_mm - 0.5 && !reached_safe) max_off_axis_mm = std::max(max_off_axis_mm, (d - along * out).norm());
    if (i > 0) max_drop_mm = std::max(max_drop_mm, cups[i - 1].translation().z() - cups[i].translation().z());
    if (cups[i].translation().z() >= r.safe_z_mm - 1e-6) reached_safe = true;
    if (reached_safe) min_z_after_safe = std::min(min_z_after_safe, cups[i].translation().z());
  }
  CHECK(cups.size() > 100);
  CHECK(max_off_axis_mm < 0.01);
  CHECK(max_drop_mm < 1e-6);
  CHECK(reached_safe);
  CHECK(min_z_after_safe >= r.safe_z_mm - 1e-6);
  CHECK(translation_distance_mm(rig.robot_pose(), to_isometry(cell.robot.rsi_start)) < 1e-6);
  // At the program's speeds: 30 mm out and the rise at approach speed, the rest at 0.8 max speed
  // (or the turn at the angular speed, whichever is slower), one pose per 4 ms cycle.
  const Eigen::Isometry3d up = cup0 * Eigen::Translation3d(0, 0, -r.retract_mm);
  const double rise_mm = r.safe_z_mm - up.translation().z();
  Eigen::Isometry3d safe = up;
  safe.translation().z() = r.safe_z_mm;
  const Eigen::Isometry3d cup_start = cup_of(to_isometry(cell.robot.rsi_start), r);
  const double last_s = std::max((cup_start.translation() - safe.translation()).norm() / r.fast_mm_s,
                                 rotation_distance_deg(safe, cup_start) / r.turn_deg_s);
  const double expected_cycles = (r.retract_mm / r.slow_mm_s + rise_mm / r.slow_mm_s + last_s) / 0.004;
  CHECK(static_cast<double>(rig.sim_robot->counters().return_cycles) == Approx(expected_cycles).margin(3));
  CHECK(rig.motion.status().counters.sessions_refused == 0);
}

TEST_CASE("a session that starts away from robot.rsi_start is refused naming both poses; within tolerance it is taken") {
  const CellConfig cell = sim_cell();
  RobotRig rig(cell.robot);
  rig.motion.move_linear(flange(540, 20, 470), 200);
  rig.restart_session_where_it_stands();  // a controller program without the way back
  REQUIRE(wait_until([&] { return rig.motion.status().ready_session == 2; }, 10.0));
  const Eigen::Isometry3d before = rig.robot_pose();
  for (int attempt = 0; attempt < 2; ++attempt) {  // every move, not only the first
    try {
      rig.motion.move_linear(flange(520, 0, 480), 100);
      FAIL("a move went ahead in a session that started away from robot.rsi_start");
    } catch (const DeviceError& e) {
      CHECK_THAT(e.what(), Catch::Contains("RSI session 2 started at {X 540.00 Y 20.00 Z 470.00") &&
                               Catch::Contains("not at robot.rsi_start {X 500.00 Y 0.00 Z 500.00") &&
                               Catch::Contains("KRL program"));
    }
  }
  CHECK(translation_distance_mm(rig.robot_pose(), before) < 1e-6);
  CHECK(rig.motion.status().counters.sessions_refused == 1);
  CHECK_THAT(rig.motion.status().session_note, Catch::Contains("not at robot.rsi_start"));

  // 0.5 mm and 0.05 deg off (a real robot's LIN ends within its positioning accuracy): taken.
  KukaFrame near = cell.robot.rsi_start;
  near.x_mm += 0.5;
  near.c_deg -= 0.05;
  rig.rsi_start = near;
  rig.restart_session();
  REQUIRE(wait_until([&] { return rig.motion.status().ready_session == 3; }, 10.0));
  CHECK_THROWS_AS(rig.motion.move_linear(flange(520, 0, 480), 100), DeviceError);  // moved in 1: restart reported
  rig.motion.move_linear(flange(520, 0, 480), 100);
  check_at(rig, flange(520, 0, 480));
  CHECK(rig.motion.status().counters.sessions_refused == 1);
  CHECK(rig.motion.status().session_note.empty());
}

namespace {

// A daemon killed with the correction of a move in force: its replies stop (the robot counts
// them late) and a second RsiMotion binds the same port, as a restarted daemon does.
struct Handover {
  explicit Handover(const CellConfig& cell, int timeout_cycles) {
    auto first = std::make_unique<RsiMotion>();
    first->configure(motion_settings(cell.robot));
    port = first->bound_port();
    sim::SimRobotConfig c = sim_robot_config(cell.robot, port);
    c.timeout_cycles = timeout_cycles;
    robot = std::make_unique<sim::SimRobot>(c);
    first->activate();
    robot->start();
    first->move_linear(flange(600, 50, 450, 0, 8, 180), 200);  // 114 mm, 8 deg from the start pose
    robot->inject(sim::SimFault::drop_reply, 100000);  // from now on nothing the sensor sends counts
    // The cycle under way when injected still takes a reply: let it pass before the Stop.
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    first.reset();  // its Stop is lost too; the socket closes
    RsiMotionSettings s = motion_settings(cell.robot);
    s.driver.port = port;
    second.configure(s);
    second.activate();
  }
  ~Handover() {
    second.deactivate();
    robot->stop();
  }
  std::uint16_t port = 0;
  std::unique_ptr<sim::SimRobot> robot;
  RsiMotion second;
};

}  // namespace

TEST_CASE("a session running before the daemon heard it is held without a step and ended; the move waits for the next") {
  const CellConfig cell = sim_cell();
  Handover h(cell, 400);  // the controller's Timeout is long: the daemon's Stop ends it
  REQUIRE(wait_until([&] { return h.second.status().counters.sessions_joined == 1; }, 5.0));
  auto move = std::async(std::launch::async, [&] { h.second.move_linear(flange(520, -30, 480), 200); });
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  CHECK_THAT(h.second.status().session_note, Catch::Contains("running before we heard it"));
  Supervisor supervisor(*h.robot);
  h.robot->inject(sim::SimFault::drop_reply, -100000);  // the replies get through again
  move.get();  // no exception: the move went ahead on the next session
  CHECK(translation_distance_mm(to_isometry(h.robot->tcp_pose()), flange(520, -30, 480)) <= 0.1);
  const auto ended = supervisor.ended();
  REQUIRE_FALSE(ended.empty());
  CHECK(ended.front() == sim::SimStopReason::stop_requested);  // our Stop, not a correction step trip
  CHECK(h.second.status().counters.sessions_waited_out == 1);
  CHECK(h.second.status().counters.streamers_built == 1);
  CHECK(h.robot->counters().clamped_cycles == 0);
}

TEST_CASE("a session that dies before any motion is waited out, not a fault: the move goes ahead on the next") {
  const CellConfig cell = sim_cell();
  Handover h(cell, 100);  // it dies of RSITimeout before the daemon's replies count again
  Supervisor supervisor(*h.robot, 500);
  auto move = std::async(std::launch::async, [&] { h.second.move_linear(flange(480, 20, 500), 200); });
  REQUIRE(wait_until([&] { return !h.robot->running(); }, 5.0));
  h.robot->inject(sim::SimFault::drop_reply, -100000);
  // Visible in the status while it waits (the next session comes 500 ms later, after the way back).
  const bool noted = wait_until(
      [&] { return h.second.status().session_note.find("waiting for the next RSI session") != std::string::npos; }, 2.0);
  move.get();
  CHECK(translation_distance_mm(to_isometry(h.robot->tcp_pose()), flange(480, 20, 500)) <= 0.1);
  const auto ended = supervisor.ended();
  REQUIRE_FALSE(ended.empty());
  CHECK(ended.front() == sim::SimStopReason::rsi_timeout);
  const auto counters = h.second.status().counters;
  CHECK(counters.sessions_waited_out >= 1);
  CHECK(counters.moves == 1);
  CHECK(counters.moves_failed == 0);
  CHECK(noted);
  CHECK(h.second.status().session_note.empty());
}

TEST_CASE("a new session whose first telegrams waited in our socket is ours: moved in, not taken for one running before") {
  // The RSI thread reads a new session late (here: not running yet; in CI: a stall at the
  // session's start) and answers the newest telegram, whose Delay counts the ones it skipped.
  // That Delay is ours; it was taken for a session left by a dead daemon and ended (stress run,
  // test_devices_rsi 1 of 4 under load: "Delay 7 in its first telegram").
  const CellConfig cell = sim_cell();
  RsiMotion motion;
  motion.configure(motion_settings(cell.robot));
  sim::SimRobotConfig c = sim_robot_config(cell.robot, motion.bound_port());
  c.timeout_cycles = 400;  // the robot waits for our first reply longer than the RSI thread takes to start
  sim::SimRobot robot(c);
  robot.start();
  REQUIRE(wait_until([&] { return robot.counters().delay >= 5; }, 5.0));
  motion.activate();
  motion.move_linear(flange(520, -30, 480), 200);
  CHECK(translation_distance_mm(to_isometry(robot.tcp_pose()), flange(520, -30, 480)) <= 0.1);
  CHECK(motion.status().counters.sessions_joined == 0);
  CHECK(motion.status().session_note.empty());
  CHECK(robot.counters().max_delay >= 5);  // the first reply came after skipped telegrams
  CHECK(robot.running());                  // the session was not ended
  motion.deactivate();
  robot.stop();
}
