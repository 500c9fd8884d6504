// Pinning the driver's threads (RsiDriverSettings::cpu, standby_cpu; cell config robot.rsi_cpu,
// robot.rsi_standby_cpu): the kernel's own record of each thread's CPUs (thread_affinity.h) is
// the truth, the driver's status must agree with it, and a CPU the process may not use is a
// warning and an unpinned thread that still answers the robot, never a crash or a dead link.
#include <catch2/catch.hpp>
#include <spdlog/sinks/ringbuffer_sink.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <memory>

#include "core/common/error.h"
#include "tests/kuka_rsi/rsi_test_support.h"
#include "tests/kuka_rsi/thread_affinity.h"

using namespace rsi_test;

namespace {

// Keeps the last log lines of the default logger while it lives.
class LogCapture {
 public:
  LogCapture() : sink_(std::make_shared<spdlog::sinks::ringbuffer_sink_mt>(256)) {
    spdlog::default_logger()->sinks().push_back(sink_);
  }
  ~LogCapture() {
    auto& sinks = spdlog::default_logger()->sinks();
    sinks.erase(std::remove(sinks.begin(), sinks.end(), sink_), sinks.end());
  }
  bool contains(const std::string& text) const {
    const auto lines = sink_->last_formatted();
    return std::any_of(lines.begin(), lines.end(), [&](const std::string& l) { return l.find(text) != std::string::npos; });
  }

 private:
  std::shared_ptr<spdlog::sinks::ringbuffer_sink_mt> sink_;
};

// A driver answering the simulated robot with the given threads' CPUs, until it goes out of scope.
struct PinnedLink {
  PinnedLink(int cpu, bool standby, int standby_cpu) {
    auto settings = driver_settings();
    settings.cpu = cpu;
    settings.standby_reply = standby;
    settings.standby_cpu = standby_cpu;
    driver.configure(settings);
    robot = std::make_unique<SimRobot>(robot_config(driver.bound_port()));
    driver.activate(&handler);
    robot->start();
  }
  ~PinnedLink() {
    robot->stop();
    driver.deactivate();
  }
  // The link works: the driver is active and the robot got replies (not: all in time; the
  // machine is shared and that is the bench's business).
  bool answers() {
    const std::uint64_t before = driver.status().counters.replies;
    return wait_cycles(*robot, 50) && robot->running() && driver.state() == RsiState::active &&
           driver.status().counters.replies >= before + 25;
  }
  BlendHandler handler;
  RsiDriver driver;
  std::unique_ptr<SimRobot> robot;
};

}  // namespace

TEST_CASE("settings_from takes the threads' CPUs, spin and standby delay from the cell config") {
  RobotSpec robot;
  const RsiDriverSettings defaults = settings_from(robot);
  CHECK(defaults.cpu == -1);
  CHECK(defaults.standby_cpu == -1);
  CHECK(defaults.spin_us == 0);
  CHECK(defaults.standby_after_us == 2000);
  robot.rsi_standby_reply = true;
  robot.rsi_cpu = 1;
  robot.rsi_standby_cpu = 0;
  robot.rsi_spin_us = 150;
  robot.rsi_standby_after_us = 1700;
  const RsiDriverSettings s = settings_from(robot);
  CHECK(s.standby_reply);
  CHECK(s.cpu == 1);
  CHECK(s.standby_cpu == 0);
  CHECK(s.spin_us == 150);
  CHECK(s.standby_after_us == 1700);
}

TEST_CASE("the RSI and standby threads run on the CPUs they are pinned to") {
  const auto cpus = two_usable_cpus();
  if (!cpus) {
    WARN("fewer than two usable CPUs: nothing to pin apart");
    return;
  }
  // Both ways round, so that neither CPU is where the threads happened to be.
  for (const auto& [rsi_cpu, standby_cpu] : {*cpus, std::pair{cpus->second, cpus->first}}) {
    CAPTURE(rsi_cpu, standby_cpu);
    PinnedLink link(rsi_cpu, true, standby_cpu);
    REQUIRE(link.answers());
    CHECK(allowed_cpus_of_thread("rsi") == std::to_string(rsi_cpu));
    CHECK(allowed_cpus_of_thread("rsi-standby") == std::to_string(standby_cpu));
    const RsiStatus status = link.driver.status();
    CHECK(status.cpu == rsi_cpu);
    CHECK(status.pinned);
    CHECK(status.standby_running);
    CHECK(status.standby_cpu == standby_cpu);
    CHECK(status.standby_pinned);
  }
}

TEST_CASE("unpinned threads keep the process's CPUs and say so") {
  PinnedLink link(-1, true, -1);
  REQUIRE(link.answers());
  CHECK(allowed_cpus_of_thread("rsi") == allowed_cpus_of_process());
  CHECK(allowed_cpus_of_thread("rsi-standby") == allowed_cpus_of_process());
  const RsiStatus status = link.driver.status();
  CHECK_FALSE(status.pinned);
  CHECK(status.standby_running);
  CHECK_FALSE(status.standby_pinned);
}

TEST_CASE("a CPU the process may not use: a warning, the thread runs unpinned and the link works") {
  const auto bad = unusable_cpu();
  REQUIRE(bad);
  const std::string bad_text = std::to_string(*bad);
  LogCapture logs;

  SECTION("the RSI thread's") {
    PinnedLink link(*bad, false, -1);
    REQUIRE(link.answers());
    CHECK(allowed_cpus_of_thread("rsi") == allowed_cpus_of_process());
    CHECK(link.driver.status().cpu == *bad);
    CHECK_FALSE(link.driver.status().pinned);
    CHECK(wait_until([&] { return logs.contains("cannot pin the RSI thread to CPU " + bad_text); }));
    CHECK(allowed_cpus_of_threads_named("rsi-standby").empty());  // standby off: no such thread
  }
  SECTION("the standby thread's") {
    PinnedLink link(-1, true, *bad);
    REQUIRE(link.answers());
    CHECK(allowed_cpus_of_thread("rsi-standby") == allowed_cpus_of_process());
    const RsiStatus status = link.driver.status();
    CHECK(status.standby_running);
    CHECK(status.standby_cpu == *bad);
    CHECK_FALSE(status.standby_pinned);
    CHECK(wait_until([&] { return logs.contains("cannot pin the standby thread to CPU " + bad_text); }));
    CHECK_FALSE(logs.contains("cannot pin the RSI thread"));
  }
}

TEST_CASE("a CPU number no cpu_set_t holds is refused at configure") {
  for (const int cpu : {-2, CPU_SETSIZE, 100000}) {
    CAPTURE(cpu);
    RsiDriver driver;
    auto settings = driver_settings();
    settings.cpu = cpu;
    CHECK_THROWS_WITH(driver.configure(settings), Catch::Contains("a CPU to pin to must be -1 (none) or 0..1023"));
    settings.cpu = -1;
    settings.standby_reply = true;
    settings.standby_cpu = cpu;
    CHECK_THROWS_AS(driver.configure(settings), ConfigError);
    CHECK(driver.state() == RsiState::unconfigured);
  }
}
