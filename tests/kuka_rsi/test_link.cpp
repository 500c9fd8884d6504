// The driver against the simulated controller over real UDP on loopback (ephemeral ports):
// normal operation, every injected network fault, link loss and recovery, new sessions,
// RSITimeout, and the controller-side checks (SENTYPE, Stop, step limit, HOLDON).
#include <catch2/catch.hpp>

#include "core/common/error.h"
#include "core/geometry/interpolation.h"
#include "tests/kuka_rsi/rsi_test_support.h"

using namespace rsi_test;

namespace {

struct Link {
  explicit Link(RsiDriverSettings settings = driver_settings(), RsiCycleHandler* handler = nullptr,
                std::function<void(SimRobotConfig&)> tweak = {}) {
    driver.configure(settings);
    auto config = robot_config(driver.bound_port());
    if (tweak) tweak(config);
    robot = std::make_unique<SimRobot>(config);
    driver.activate(handler);
  }
  ~Link() {
    robot->stop();
    driver.deactivate();
  }
  RsiDriver driver;
  std::unique_ptr<SimRobot> robot;
};

}  // namespace

TEST_CASE("the driver answers the newest telegram of every cycle, to the robot's source port") {
  BlendHandler handler;
  Link link(driver_settings(), &handler);
  REQUIRE(link.driver.state() == RsiState::waiting_for_robot);
  link.robot->start();
  REQUIRE(wait_cycles(*link.robot, 200));
  // The robot's source port is not the port we listen on, so a good reply proves we answered
  // the datagram's source address.
  CHECK(link.robot->robot_port() != link.driver.bound_port());
  CHECK(link.driver.state() == RsiState::active);
  // The counts are compared once both sides are still: read while the robot sends, the robot's
  // count runs ahead of the driver's by whatever the test thread's own delay between the two
  // reads was (and the driver counts a reply after sendto). The link loss that follows the stop
  // means the RSI thread has read and answered everything the robot sent.
  link.robot->stop();
  REQUIRE(wait_until([&] { return link.driver.state() == RsiState::link_lost; }));
  const auto status = link.driver.status();
  const auto robot = link.robot->counters();
  // Every telegram is answered or, when the thread was held up (this is a shared VM), superseded
  // by a newer one that was answered instead; never answered twice.
  const auto c = status.counters;
  CHECK(c.replies + c.stale_skipped == robot.telegrams_sent);
  CHECK(robot.repeated_replies == 0);
  CHECK(robot.good_replies >= robot.cycles / 2);
  CHECK(c.link_losses == 1);  // the stop's
  CHECK(status.counters.sessions == 1);
  CHECK(status.counters.garbage == 0);
  CHECK(status.reply_latency.count == status.counters.replies);
  CHECK(status.counters.interval_mean_ms == Approx(4.0).margin(0.2));
  CHECK(handler.session_starts.load() == 1);
}

TEST_CASE("the start-up telegram without IPOC is skipped") {
  Link link(driver_settings(), nullptr, [](SimRobotConfig& c) { c.empty_first_telegram = true; });
  link.robot->start();
  REQUIRE(wait_cycles(*link.robot, 50));
  const auto status = link.driver.status();
  CHECK(status.counters.without_ipoc == 1);
  CHECK(status.state == RsiState::active);
  CHECK(link.robot->counters().good_replies >= 25);
}

TEST_CASE("network faults are absorbed without a fault or a second reply per IPOC") {
  BlendHandler handler;
  Link link(driver_settings(), &handler);
  link.robot->start();
  REQUIRE(wait_cycles(*link.robot, 20));

  SECTION("dropped telegrams show up as IPOC gaps and robot-side lates") {
    link.robot->inject(SimFault::drop_telegram, 5);
    REQUIRE(wait_cycles(*link.robot, 30));
    CHECK(link.driver.status().counters.ipoc_gaps >= 5);
    CHECK(link.robot->counters().late_cycles >= 5);
    CHECK(link.driver.status().counters.late_replies >= 1);  // the robot's Delay told us
  }
  SECTION("duplicates are answered once") {
    link.robot->inject(SimFault::duplicate, 10);
    REQUIRE(wait_cycles(*link.robot, 30));
    const auto c = link.driver.status().counters;
    CHECK(c.duplicates + c.stale_skipped >= 10);
    CHECK(link.robot->counters().repeated_replies == 0);
  }
  SECTION("an older telegram arriving after a newer one is ignored") {
    link.robot->inject(SimFault::reorder, 10);
    REQUIRE(wait_cycles(*link.robot, 30));
    CHECK(link.driver.status().counters.reordered >= 10);
    CHECK(link.robot->counters().repeated_replies == 0);
    CHECK(link.driver.status().counters.sessions == 1);
  }
  SECTION("garbage is counted and skipped") {
    link.robot->inject(SimFault::garbage, 12);
    REQUIRE(wait_cycles(*link.robot, 30));
    CHECK(link.driver.status().counters.garbage == 12);
    CHECK(link.robot->counters().bad_replies == 0);  // garbage is never answered
  }
  SECTION("telegrams delayed past the cycle make late replies the robot reports in Delay") {
    link.robot->inject(SimFault::delay_telegram, 3, 6000);
    REQUIRE(wait_cycles(*link.robot, 30));
    CHECK(link.robot->counters().late_cycles >= 3);
    CHECK(link.driver.status().counters.max_delay >= 1);
  }
  CHECK(link.driver.state() == RsiState::active);
  CHECK(link.robot->running());
  CHECK(handler.session_starts.load() == 1);
}

TEST_CASE("link loss is detected within the configured cycles and the session resumes") {
  auto settings = driver_settings();
  settings.link_lost_cycles = 10;
  Link link(settings);
  link.robot->start();
  REQUIRE(wait_cycles(*link.robot, 20));
  link.robot->inject(SimFault::silence, 60);
  REQUIRE(wait_until([&] { return link.driver.state() == RsiState::link_lost; }, 2.0));
  // How long after the last telegram the loss was declared (polled every 1 ms).
  const auto now_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                          std::chrono::steady_clock::now().time_since_epoch()).count();
  StampedPose last;
  REQUIRE(link.driver.pose_history().latest(last));
  const double silent_cycles = static_cast<double>(now_ns - last.t_ns) / 4e6;
  CHECK(silent_cycles >= 10.0);
  CHECK(silent_cycles <= 16.0);  // 10 + the poll period + this thread's own polling on a shared VM
  CHECK(link.driver.status().counters.link_losses == 1);
  REQUIRE(wait_until([&] { return link.driver.state() == RsiState::active; }, 2.0));
  const auto c = link.driver.status().counters;
  CHECK(c.sessions == 1);          // IPOC went on: the same session
  CHECK(c.ipoc_gaps >= 55);
}

TEST_CASE("a new RSI session is recognised by the IPOC jump back or a long silence") {
  BlendHandler handler;
  auto settings = driver_settings();
  settings.rsi_timeout_cycles = 20;
  Link link(settings, &handler);
  link.robot->start(1'000'000);
  REQUIRE(wait_cycles(*link.robot, 20));
  link.robot->stop();  // E-stop: the stream just ends
  REQUIRE(wait_until([&] { return link.driver.state() == RsiState::link_lost; }));
  link.robot->start(5000);  // IPOC jumped back
  REQUIRE(wait_until([&] { return link.driver.session() == 2 && link.driver.state() == RsiState::active; }));
  REQUIRE(wait_cycles(*link.robot, 20));
  link.robot->stop();
  REQUIRE(wait_until([&] { return link.driver.state() == RsiState::link_lost; }));
  link.robot->start(2'000'000);  // IPOC ahead by far more than Timeout cycles
  REQUIRE(wait_until([&] { return link.driver.session() == 3 && link.driver.state() == RsiState::active; }));
  REQUIRE(wait_cycles(*link.robot, 5));
  CHECK(handler.session_starts.load() == 3);
  CHECK(link.driver.status().counters.link_losses == 2);
}

TEST_CASE("RSITimeout surfaces as a fault with its cause and recovers after acknowledgement") {
  auto settings = driver_settings();
  settings.rsi_timeout_cycles = 10;
  settings.link_lost_cycles = 5;
  Link link(settings, nullptr, [](SimRobotConfig& c) { c.timeout_cycles = 10; });
  link.robot->start();
  REQUIRE(wait_cycles(*link.robot, 20));
  link.robot->inject(SimFault::drop_reply, 50);
  REQUIRE(wait_until([&] { return !link.robot->running(); }));
  CHECK(link.robot->counters().stop_reason == SimStopReason::rsi_timeout);
  REQUIRE(wait_until([&] { return link.driver.state() == RsiState::faulted; }));
  const auto status = link.driver.status();
  CHECK(status.fault == RsiFault::rsi_timeout);
  CHECK_THAT(status.fault_message, Catch::Contains("RSITimeout") && Catch::Contains("Timeout 10"));
  CHECK(status.counters.max_delay == 9);
  CHECK_FALSE(link.driver.recent_cycles(32).empty());

  link.driver.acknowledge_fault();
  REQUIRE(wait_until([&] { return link.driver.state() == RsiState::waiting_for_robot; }));
  link.robot->start();
  REQUIRE(wait_until([&] { return link.driver.state() == RsiState::active; }));
  REQUIRE(wait_cycles(*link.robot, 20));
  CHECK(link.robot->counters().good_replies >= 10);
}

TEST_CASE("total-late Timeout counting is selectable in the simulated robot") {
  Link link(driver_settings(), nullptr, [](SimRobotConfig& c) {
    c.timeout_cycles = 6;
    c.timeout_counts_consecutive = false;
  });
  link.robot->start();
  REQUIRE(wait_cycles(*link.robot, 10));
  for (int i = 0; i < 3 && link.robot->running(); ++i) {
    link.robot->inject(SimFault::drop_reply, 2);
    wait_cycles(*link.robot, 10);
  }
  REQUIRE(wait_until([&] { return !link.robot->running(); }));
  CHECK(link.robot->counters().stop_reason == SimStopReason::rsi_timeout);
  CHECK(link.robot->counters().max_delay < 6);  // never 6 in a row, 6 in total
}

TEST_CASE("the controller refuses a wrong SENTYPE, obeys Stop and trips on a correction step") {
  SECTION("SENTYPE") {
    auto settings = driver_settings();
    settings.format.sentype = "NotImFree";
    Link link(settings);
    link.robot->start();
    REQUIRE(wait_until([&] { return !link.robot->running(); }));
    CHECK(link.robot->counters().stop_reason == SimStopReason::sentype_mismatch);
  }
  SECTION("Stop") {
    BlendHandler handler;
    Link link(driver_settings(), &handler);
    link.robot->start();
    REQUIRE(wait_cycles(*link.robot, 10));
    handler.stop = true;
    REQUIRE(wait_until([&] { return !link.robot->running(); }));
    CHECK(link.robot->counters().stop_reason == SimStopReason::stop_requested);
  }
  SECTION("step") {
    BlendHandler handler;
    Link link(driver_settings(), &handler);
    link.robot->start();
    REQUIRE(wait_cycles(*link.robot, 10));
    handler.jump_mm = 5.0;
    REQUIRE(wait_until([&] { return !link.robot->running(); }));
    CHECK(link.robot->counters().stop_reason == SimStopReason::correction_limit);
  }
}

TEST_CASE("HOLDON=1 keeps the correction through a late cycle, HOLDON=0 drops it to zero") {
  for (const bool holdon : {true, false}) {
    BlendHandler handler({3, 0, 0, 0, 0, 0}, 50);
    Link link(driver_settings(), &handler, [holdon](SimRobotConfig& c) {
      c.holdon = holdon;
      c.max_step_mm = 100;  // let the HOLDON=0 jump through so that we can see it
    });
    link.robot->start();
    REQUIRE(wait_cycles(*link.robot, 80));
    link.robot->inject(SimFault::drop_reply, 1);
    REQUIRE(wait_cycles(*link.robot, 10));
    const auto record = link.robot->record();
    bool saw_late = false;
    for (const auto& r : record) {
      if (r.ipoc == record.front().ipoc || r.reply_in_time || r.delay == 0) continue;
      if (r.ipoc < record.front().ipoc + 60 * 4) continue;
      saw_late = true;
      CHECK(r.correction[0] == Approx(holdon ? 3.0 : 0.0));
    }
    CHECK(saw_late);
  }
}

TEST_CASE("the pose history gives a time window for interpolation, oldest first") {
  Link link;
  link.robot->start();
  REQUIRE(wait_cycles(*link.robot, 100));
  const auto& history = link.driver.pose_history();
  StampedPose newest;
  REQUIRE(history.latest(newest));
  const std::int64_t t1 = newest.t_ns - 40'000'000, t0 = t1 - 100'000'000;
  const auto window = history.window(t0, t1);
  REQUIRE(window.size() >= 10);  // one sample per telegram received
  CHECK(window.front().t_ns <= t0);
  CHECK(window.back().t_ns >= t1);
  for (std::size_t i = 1; i < window.size(); ++i) CHECK(window[i].t_ns > window[i - 1].t_ns);
  // The gap allowed is wider than the ~100 ms for which this VM stops the simulated controller's
  // vCPU under load (no telegrams sent then); the driver's own stalls leave no gap (superseded
  // telegrams are kept with their kernel receipt times).
  const auto pose = pose_at(window, (t0 + t1) / 2, 250'000'000);
  REQUIRE(pose);
  CHECK(pose->translation().z() == Approx(500.0).margin(1e-6));  // the sim's start pose
}

namespace {
// Busy for `busy_ms` on every `every`-th cycle, as a stalled RSI thread would be.
class StallingHandler : public RsiCycleHandler {
 public:
  StallingHandler(int every, int busy_ms) : every_(every), busy_ns_(std::int64_t{busy_ms} * 1'000'000) {}
  void on_cycle(const RsiCycle& cycle, RsiCommand&) noexcept override {
    if (cycle.cycle_in_session == 0 || cycle.cycle_in_session % static_cast<std::uint64_t>(every_) != 0) return;
    const auto until = std::chrono::steady_clock::now() + std::chrono::nanoseconds(busy_ns_);
    while (std::chrono::steady_clock::now() < until) {
    }
  }

 private:
  int every_;
  std::int64_t busy_ns_;
};
}  // namespace

TEST_CASE("a telegram that waited in the socket keeps the kernel's receipt time") {
  StallingHandler handler(20, 6);  // 6 ms busy: the next telegram (due 4 ms later) waits ~2 ms
  Link link(driver_settings(), &handler);
  link.robot->start();
  REQUIRE(wait_cycles(*link.robot, 130));
  const auto status = link.driver.status();
  REQUIRE(status.kernel_timestamps);
  CHECK(status.wakeup_latency.count >= status.counters.replies);
  // After each stall the next telegram was read ~2 ms after it arrived; its stamp says when it
  // arrived (about one cycle after the stalled one), not when it was read (about 6 ms after).
  // The VM may delay single telegrams, so one clear case out of the six stalls is required.
  const auto log = link.driver.recent_cycles(200);
  int waited = 0, stamped_on_arrival = 0;
  for (std::size_t i = 1; i < log.size(); ++i) {
    if (log[i].ipoc != log[i - 1].ipoc + 4 || log[i].wakeup_ns < 1'000'000) continue;
    ++waited;
    const double gap_ms = static_cast<double>(log[i].t_rx_ns - log[i - 1].t_rx_ns) / 1e6;
    if (gap_ms < 5.0) ++stamped_on_arrival;
  }
  CHECK(waited >= 1);
  CHECK(stamped_on_arrival >= 1);
}

TEST_CASE("with spin_us the RSI thread is already polling when most telegrams arrive") {
  auto settings = driver_settings();
  settings.spin_us = 300;
  Link link(settings);
  link.robot->start();
  REQUIRE(wait_cycles(*link.robot, 200));
  const auto c = link.driver.status().counters;
  CHECK(c.spin_hits >= 50);
  CHECK(c.spin_hits + c.spin_misses <= c.replies + c.stale_skipped + 2);
  CHECK(link.robot->counters().good_replies >= 150);
  CHECK(link.robot->counters().repeated_replies == 0);
}

TEST_CASE("spin_us must leave the thread asleep for most of the cycle") {
  RsiDriver driver;
  auto settings = driver_settings();
  settings.spin_us = 2000;
  CHECK_THROWS_AS(driver.configure(settings), ConfigError);
  settings.spin_us = -1;
  CHECK_THROWS_AS(driver.configure(settings), ConfigError);
}

TEST_CASE("the simulated controller attributes every late cycle to its own clock or to the sensor") {
  Link link;
  link.robot->start();
  REQUIRE(wait_cycles(*link.robot, 20));
  link.robot->inject(SimFault::drop_reply, 5);  // the robot sent on time: lates on the sensor side
  REQUIRE(wait_cycles(*link.robot, 30));
  const auto c = link.robot->counters();
  CHECK(c.kernel_timestamps);
  CHECK(c.late_cycles >= 5);
  CHECK(c.late_robot_on_time >= 3);  // unless the VM stalled the robot at most of those ticks
  CHECK(c.late_robot_late + c.late_robot_on_time == c.late_cycles);
  // SCHED_FIFO verified by the robot thread; granted to both or to neither (same process).
  CHECK(c.realtime_scheduling == link.driver.status().realtime_scheduling);
}

namespace {
// Turns the tool about one fixed base axis through the ABC singularity (B = 90 deg on the way),
// at `deg_per_cycle`, with an optional extra jump of the turn at one cycle.
class TurnHandler : public RsiCycleHandler {
 public:
  TurnHandler(double deg_per_cycle, double total_deg) : step_deg_(deg_per_cycle), total_deg_(total_deg) {}
  void on_cycle(const RsiCycle&, RsiCommand& command) noexcept override {
    // Called only for cycles the robot takes (the driver holds the others), one step each.
    ++steps_;
    double angle_deg = std::min(total_deg_, step_deg_ * static_cast<double>(steps_));
    if (jump_at.load() != 0 && steps_ >= jump_at.load()) angle_deg += 1.0;
    const Eigen::Vector3d axis = Eigen::Vector3d(0.05, 1.0, 0.02).normalized();
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = Eigen::AngleAxisd(pelletcell::deg_to_rad(angle_deg), axis).toRotationMatrix();
    const pelletcell::KukaFrame abc = pelletcell::to_kuka(T);
    command.cart_correction = {0, 0, 0, abc.a_deg, abc.b_deg, abc.c_deg};
    if (std::abs(abc.b_deg) > max_b_deg.load()) max_b_deg.store(std::abs(abc.b_deg));
    cycles.fetch_add(1);
  }
  std::atomic<std::uint64_t> jump_at{0};
  std::atomic<double> max_b_deg{0};
  std::atomic<std::uint64_t> cycles{0};

 private:
  double step_deg_, total_deg_;
  std::uint64_t steps_ = 0;  // RSI thread only
};
}  // namespace

TEST_CASE("the rotation step limit judges the turn, not A/B/C: a smooth turn through B = 90 passes") {
  auto loose = [](SimRobotConfig& c) {
    c.max_correction_deg = 180;  // only the step limit is under test
  };
  SECTION("0.15 deg per cycle through the singularity (A and C swing there) keeps the session") {
    // Slow enough that even a double step (a late cycle the driver did not hold) stays within 0.5 deg.
    TurnHandler handler(0.15, 100);
    Link link(driver_settings(), &handler, loose);
    link.robot->start();
    REQUIRE(wait_cycles(*link.robot, 800));
    INFO("stop reason: " << to_string(link.robot->counters().stop_reason));
    CHECK(handler.max_b_deg.load() > 85);  // it went through the singular region
    CHECK(link.robot->running());
    CHECK(link.robot->counters().stop_reason == SimStopReason::none);
  }
  SECTION("a 1 deg jump of the turn trips it") {
    TurnHandler handler(0.1, 20);
    handler.jump_at = 100;
    Link link(driver_settings(), &handler, loose);
    link.robot->start();
    REQUIRE(wait_until([&] { return !link.robot->running(); }));
    CHECK(link.robot->counters().stop_reason == SimStopReason::correction_limit);
  }
}
