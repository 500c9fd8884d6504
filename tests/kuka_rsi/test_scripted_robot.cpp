// The driver against a scripted robot: a plain UDP socket that sends one Rob telegram with a
// chosen IPOC, Delay and RIst at a time and reads the Sen reply, so every case is exact and
// nothing depends on timing. Covered: the hold rule (RsiDriverSettings::hold_while_late; the
// stepping handler advances its "trajectory" by 1 mm per on_cycle() call, and what the robot
// receives shows when it was advanced), and telegrams superseded in the socket kept in the pose
// history.
#include <arpa/inet.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <optional>

#include "core/common/error.h"
#include "tests/kuka_rsi/rsi_test_support.h"

using namespace rsi_test;

namespace {

class ScriptedRobot {
 public:
  explicit ScriptedRobot(std::uint16_t driver_port) {
    fd_ = socket(AF_INET, SOCK_DGRAM, 0);
    REQUIRE(fd_ >= 0);
    driver_.sin_family = AF_INET;
    driver_.sin_port = htons(driver_port);
    driver_.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  }
  ~ScriptedRobot() { close(fd_); }
  ScriptedRobot(const ScriptedRobot&) = delete;
  ScriptedRobot& operator=(const ScriptedRobot&) = delete;

  // Sends telegram `ipoc` reporting `delay`, returns the driver's reply (nullopt: none in 2 s).
  std::optional<SenTelegram> exchange(std::uint64_t ipoc, std::int64_t delay) {
    send(ipoc, delay);
    return receive();
  }
  // RIst X = actual_x_mm, the rest the sim's start pose.
  void send(std::uint64_t ipoc, std::int64_t delay, double actual_x_mm = 500) {
    RobTelegram telegram;
    telegram.has_ipoc = true;
    telegram.ipoc = ipoc;
    telegram.has_actual_pose = true;
    telegram.actual_pose = {actual_x_mm, 0, 500, 0, 0, 180};
    telegram.has_delay = true;
    telegram.delay = delay;
    std::array<char, 2048> out{};
    const std::size_t size = write_rob(out, telegram, names_, RobFormat{});
    REQUIRE(size > 0);
    REQUIRE(sendto(fd_, out.data(), size, 0, reinterpret_cast<const sockaddr*>(&driver_), sizeof(driver_)) ==
            static_cast<ssize_t>(size));
  }
  std::optional<SenTelegram> receive() {
    pollfd pfd{fd_, POLLIN, 0};
    if (poll(&pfd, 1, 2000) != 1) return std::nullopt;
    std::array<char, 4096> in{};
    const ssize_t n = recv(fd_, in.data(), in.size(), 0);
    if (n <= 0) return std::nullopt;
    SenTelegram reply;
    if (!parse_sen(std::string_view(in.data(), static_cast<std::size_t>(n)), names_, reply).ok()) return std::nullopt;
    return reply;
  }

 private:
  int fd_ = -1;
  sockaddr_in driver_{};
  RsiTelegramNames names_;
};

// x = 1 mm per cycle it is asked for; on_hold() tries to move y (the driver must not let it) and
// asks for Stop when told to.
class SteppingHandler : public RsiCycleHandler {
 public:
  void on_cycle(const RsiCycle& cycle, RsiCommand& command) noexcept override {
    if (cycle.cycle_in_session == 0) steps = 0;
    command.cart_correction[0] = static_cast<double>(++steps);
    command.stop = false;
  }
  void on_hold(const RsiCycle&, RsiCommand& command) noexcept override {
    ++holds;
    command.cart_correction[1] = 99;
    if (stop_on_hold) command.stop = true;
  }
  std::atomic<int> steps{0}, holds{0};
  std::atomic<bool> stop_on_hold{false};
};

struct Rig {
  explicit Rig(bool hold_while_late = true, bool standby_reply = false, bool realtime = false) {
    auto settings = driver_settings();
    settings.realtime = realtime;
    settings.link_lost_cycles = 1000;  // the script runs at its own pace
    settings.hold_while_late = hold_while_late;
    settings.standby_reply = standby_reply;
    driver.configure(settings);
    driver.activate(&handler);
    robot = std::make_unique<ScriptedRobot>(driver.bound_port());
  }
  ~Rig() { driver.deactivate(); }
  // The correction X the robot receives for telegram (ipoc, delay); checks nothing else moved.
  double x_for(std::uint64_t ipoc, std::int64_t delay) {
    const auto reply = robot->exchange(ipoc, delay);
    REQUIRE(reply);
    REQUIRE(reply->ipoc == ipoc);
    CHECK(reply->cart_correction[1] == 0.0);
    stop = reply->stop;
    return reply->cart_correction[0];
  }
  SteppingHandler handler;
  RsiDriver driver;
  std::unique_ptr<ScriptedRobot> robot;
  bool stop = false;
};

}  // namespace

TEST_CASE("while the robot reports a missed reply the driver resends the last correction and the handler waits") {
  Rig rig;
  CHECK(rig.x_for(1000, 0) == 1.0);
  CHECK(rig.x_for(1004, 0) == 2.0);
  // Our reply to 1004 was late: the robot still applies 1 mm. It must get 2 mm again, not 3.
  CHECK(rig.x_for(1008, 1) == 2.0);
  CHECK(rig.x_for(1012, 2) == 2.0);  // late again
  CHECK(rig.handler.steps == 2);
  CHECK(rig.handler.holds == 2);
  CHECK(rig.x_for(1016, 0) == 3.0);  // it took the resend: one step on
  CHECK(rig.handler.steps == 3);

  // A stall: we answer 1020, skip five telegrams, and meet the robot at Delay 6.
  CHECK(rig.x_for(1020, 0) == 4.0);
  CHECK(rig.x_for(1044, 6) == 4.0);
  CHECK(rig.x_for(1048, 0) == 5.0);

  // Our reply to 1052 made it (Delay 0 at 1056), then two telegrams never reached us: the robot
  // counts them as late (Delay 2 at 1068). Delay rose above the answered 0, so we hold once more
  // than needed; that only delays the move.
  CHECK(rig.x_for(1052, 0) == 6.0);
  CHECK(rig.x_for(1068, 2) == 6.0);
  // Held at Delay 3 (1072), the resend made it, two telegrams lost: Delay 2 at 1084 is below the
  // Delay we answered, so the robot took our last reply and the move goes on.
  CHECK(rig.x_for(1072, 3) == 6.0);
  CHECK(rig.x_for(1084, 2) == 7.0);
  // A controller that counted lates in total would keep reporting 2: no new late, no hold.
  CHECK(rig.x_for(1088, 2) == 8.0);

  const auto counters = rig.driver.status().counters;
  CHECK(counters.held_cycles == 5);
  CHECK(rig.handler.holds == 5);
  CHECK(rig.handler.steps == 8);
  CHECK(counters.late_replies == 7);  // every telegram with Delay > 0, held or not
  // The cycle log entry is written after the reply went out.
  REQUIRE(wait_until([&] { return rig.driver.recent_cycles(32).size() == 13; }));
  const auto log = rig.driver.recent_cycles(32);
  CHECK(log[2].ipoc == 1008);
  CHECK(log[2].held);
  CHECK(log[4].ipoc == 1016);
  CHECK_FALSE(log[4].held);
}

TEST_CASE("Stop requested while the robot holds is sent with the held correction") {
  Rig rig;
  CHECK(rig.x_for(2000, 0) == 1.0);
  CHECK(rig.x_for(2004, 0) == 2.0);
  rig.handler.stop_on_hold = true;
  CHECK(rig.x_for(2008, 1) == 2.0);
  CHECK(rig.stop);
}

TEST_CASE("a new session is never held: its first telegram reaches the handler whatever its Delay") {
  Rig rig;
  CHECK(rig.x_for(5000, 0) == 1.0);
  CHECK(rig.x_for(5004, 0) == 2.0);
  CHECK(rig.x_for(300, 4) == 1.0);  // IPOC jumped back: a new session, corrections from zero
  CHECK(rig.driver.session() == 2);
  CHECK(rig.x_for(304, 5) == 1.0);  // and within it the rule applies again
  CHECK(rig.x_for(308, 0) == 2.0);
}

TEST_CASE("with hold_while_late off (#RELATIVE) every cycle reaches the handler") {
  Rig rig(false);
  CHECK(rig.x_for(1000, 0) == 1.0);
  CHECK(rig.x_for(1004, 1) == 2.0);
  CHECK(rig.x_for(1008, 2) == 3.0);
  CHECK(rig.handler.holds == 0);
  CHECK(rig.driver.status().counters.held_cycles == 0);
}

TEST_CASE("the driver settings follow the correction mode of the cell config") {
  RobotSpec robot;
  robot.absolute_corrections = true;
  CHECK(settings_from(robot).hold_while_late);
  robot.absolute_corrections = false;
  CHECK_FALSE(settings_from(robot).hold_while_late);
}

namespace {
// Keeps the RSI thread inside on_cycle() for telegram `block_ipoc` until released, as a stall
// would, so that the telegrams sent meanwhile queue up in the socket.
class BlockingHandler : public RsiCycleHandler {
 public:
  explicit BlockingHandler(std::uint64_t block_ipoc) : block_ipoc_(block_ipoc) {}
  void on_cycle(const RsiCycle& cycle, RsiCommand&) noexcept override {
    if (cycle.telegram.ipoc != block_ipoc_) return;
    entered = true;
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(5);
    while (!released && std::chrono::steady_clock::now() < give_up) std::this_thread::yield();
  }
  std::atomic<bool> entered{false}, released{false};

 private:
  std::uint64_t block_ipoc_;
};
}  // namespace

TEST_CASE("telegrams superseded in the socket after a stall still go into the pose history") {
  BlockingHandler handler(3004);
  RsiDriver driver;
  auto settings = driver_settings();
  settings.realtime = false;
  settings.link_lost_cycles = 1000;
  driver.configure(settings);
  driver.activate(&handler);
  ScriptedRobot robot(driver.bound_port());
  REQUIRE(robot.exchange(3000, 0));
  robot.send(3004, 0, 504);
  REQUIRE(wait_until([&] { return handler.entered.load(); }));
  for (int k = 2; k <= 4; ++k) robot.send(3000 + 4 * k, 0, 500 + 4 * k);  // queued behind the stall
  handler.released = true;
  const auto first = robot.receive();
  const auto second = robot.receive();
  REQUIRE(first);
  REQUIRE(second);
  CHECK(first->ipoc == 3004);
  CHECK(second->ipoc == 3016);  // only the newest of the queue is answered
  CHECK(driver.status().counters.stale_skipped == 2);

  StampedPose newest;
  REQUIRE(wait_until([&] { return driver.pose_history().latest(newest) && newest.T.translation().x() > 515; }));
  const auto window = driver.pose_history().window(0, newest.t_ns);
  REQUIRE(window.size() == 5);  // every telegram, the two superseded ones included, in order
  for (std::size_t i = 0; i < window.size(); ++i) {
    CHECK(window[i].T.translation().x() == Approx(500.0 + 4.0 * static_cast<double>(i)));
    if (i > 0) CHECK(window[i].t_ns > window[i - 1].t_ns);
  }
  driver.deactivate();
}

namespace {
struct StandbyRig : Rig {
  // The RSI and standby threads SCHED_FIFO where permitted, as in the cell: once a stall is over
  // the RSI thread must read the next telegram within standby_after_us (2 ms) of its receipt or
  // the standby answers it, and an ordinary thread woken behind the builds on this VM often
  // takes longer than that.
  StandbyRig() : Rig(true, true, true) {}
  // Stops the RSI thread for `ms` as a stopped vCPU would, and returns once the stall has begun:
  // the hook takes effect at the top of the thread's next loop, whenever it next gets the CPU.
  void stall(int ms) {
    const auto begun = driver.test_stalls().begun;
    driver.stall_rsi_thread_for_test(ms);
    REQUIRE(wait_until([&] { return driver.test_stalls().begun > begun; }));
  }
  void wait_stall_over() {
    REQUIRE(wait_until([&] {
      const auto stalls = driver.test_stalls();
      return stalls.ended == stalls.begun;
    }));
  }
};
// Long enough for this (ordinary) test thread to make its exchanges inside it on a loaded VM;
// the link-loss clock (link_lost_cycles 1000) is 4 s.
constexpr int kStallMs = 1000;
}  // namespace

TEST_CASE("while the RSI thread is stopped the standby answers with the last correction, and the move goes on from it") {
  StandbyRig rig;
  REQUIRE(rig.driver.status().standby_running);
  CHECK(rig.x_for(1000, 0) == 1.0);
  CHECK(rig.x_for(1004, 0) == 2.0);
  rig.stall(kStallMs);
  CHECK(rig.x_for(1008, 0) == 2.0);  // the standby: the robot's correction again, a hold
  CHECK(rig.x_for(1012, 0) == 2.0);
  // Both answered while the RSI thread slept: not its replies.
  CHECK(rig.driver.test_stalls().ended == 0);
  CHECK(rig.handler.steps == 2);  // the handler is never called off the RSI thread
  CHECK(rig.handler.holds == 0);
  rig.wait_stall_over();
  CHECK(rig.x_for(1016, 0) == 3.0);  // the RSI thread again: one step on from what the robot has
  CHECK(rig.x_for(1020, 0) == 4.0);

  // The counters and the cycle log are written after the reply is sent: the robot can have the
  // last reply before the driver has counted it.
  REQUIRE(wait_until([&] { return rig.driver.recent_cycles(32).size() == 6; }));
  const auto status = rig.driver.status();
  CHECK(status.counters.standby_replies == 2);
  CHECK(status.counters.replies == 6);
  CHECK(status.counters.held_cycles == 0);  // the hold rule did not run: Delay stayed 0
  CHECK(status.state == RsiState::active);  // the standby's telegrams kept the link-loss clock going
  const auto log = rig.driver.recent_cycles(32);
  CHECK(log[2].ipoc == 1008);
  CHECK(log[2].standby);
  CHECK(log[2].held);
  CHECK(log[3].standby);
  CHECK_FALSE(log[4].standby);
  StampedPose newest;
  REQUIRE(rig.driver.pose_history().latest(newest));
  CHECK(rig.driver.pose_history().window(0, newest.t_ns).size() == 6);  // standby's telegrams included
}

TEST_CASE("the standby leaves a new session to the RSI thread") {
  StandbyRig rig;
  CHECK(rig.x_for(5000, 0) == 1.0);
  CHECK(rig.x_for(5004, 0) == 2.0);
  const auto stalled_at = std::chrono::steady_clock::now();
  rig.stall(kStallMs);
  rig.robot->send(300, 0);  // IPOC jumped back: a new session
  const auto reply = rig.robot->receive();
  REQUIRE(reply);
  // The RSI thread's, after the stall (the stall count is written before the thread answers).
  CHECK(std::chrono::steady_clock::now() - stalled_at >= std::chrono::milliseconds(kStallMs));
  CHECK(rig.driver.test_stalls().ended == 1);
  CHECK(reply->ipoc == 300);
  CHECK(reply->cart_correction[0] == 1.0);  // from zero: the new session reached the handler
  CHECK(rig.driver.session() == 2);
  CHECK(rig.driver.status().counters.standby_refused >= 1);
  CHECK(rig.driver.status().counters.standby_replies == 0);
}

TEST_CASE("standby settings are checked") {
  RsiDriver driver;
  auto settings = driver_settings();
  settings.standby_reply = true;
  settings.standby_after_us = 4000;
  CHECK_THROWS_AS(driver.configure(settings), ConfigError);
  settings.standby_after_us = 2000;
  settings.cpu = 1;
  settings.standby_cpu = 1;
  CHECK_THROWS_AS(driver.configure(settings), ConfigError);
}

TEST_CASE("the standby reply follows the cell config") {
  RobotSpec robot;
  CHECK_FALSE(settings_from(robot).standby_reply);
  robot.rsi_standby_reply = true;
  CHECK(settings_from(robot).standby_reply);
}
