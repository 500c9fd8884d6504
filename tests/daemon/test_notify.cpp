// The notify protocol (path and abstract sockets), the watchdog's pings and their withholding
// when the controller is not alive, and the logging helpers.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <atomic>
#include <thread>

#include "daemon/logging/logging.h"
#include "daemon/notify/sd_notify.h"
#include "daemon/notify/watchdog.h"
#include "tests/daemon/notify_listener.h"
#include "tests/daemon/temp_dir.h"

using namespace pelletcell::daemon;
using pelletcell::daemon::test::NotifyListener;
using pelletcell::daemon::test::TempDir;

TEST_CASE("notify messages arrive on a path socket and an abstract one", "[notify]") {
  TempDir dir;
  NotifyListener on_path(dir.file("notify"));
  REQUIRE(on_path.bound());
  const Notifier to_path(on_path.path());
  CHECK(to_path.send("READY=1"));
  CHECK(on_path.receive(1000) == std::optional<std::string>("READY=1"));

  NotifyListener abstract("@pelletcell-test-" + std::to_string(getpid()));
  REQUIRE(abstract.bound());
  const Notifier to_abstract(abstract.path());
  CHECK(to_abstract.send(status_message("picking\ninserted 3")));
  CHECK(abstract.receive(1000) == std::optional<std::string>("STATUS=picking inserted 3"));
}

TEST_CASE("without NOTIFY_SOCKET nothing is sent and nothing fails", "[notify]") {
  const Notifier none;
  CHECK_FALSE(none.enabled());
  CHECK_FALSE(none.send("READY=1"));
  TempDir dir;
  const Notifier nobody_listens(dir.file("absent"));
  CHECK_FALSE(nobody_listens.send("READY=1"));
}

TEST_CASE("the watchdog timeout comes from WATCHDOG_USEC for our pid only", "[notify]") {
  using std::chrono::microseconds;
  CHECK(parse_watchdog_timeout("10000000", nullptr, 42) == microseconds(10'000'000));
  CHECK(parse_watchdog_timeout("500000", "42", 42) == microseconds(500'000));
  CHECK_FALSE(parse_watchdog_timeout("500000", "43", 42));
  CHECK_FALSE(parse_watchdog_timeout(nullptr, "42", 42));
  CHECK_FALSE(parse_watchdog_timeout("0", nullptr, 42));
  CHECK_FALSE(parse_watchdog_timeout("12x", nullptr, 42));
  CHECK_FALSE(parse_watchdog_timeout("", nullptr, 42));
}

TEST_CASE("the watchdog pings at half the timeout while healthy and stops when not", "[notify][watchdog]") {
  TempDir dir;
  NotifyListener listener(dir.file("notify"));
  REQUIRE(listener.bound());
  const Notifier notifier(listener.path());
  std::atomic<bool> healthy{true};
  std::atomic<int> checks{0};
  Watchdog watchdog(notifier, std::chrono::milliseconds(40), [&] {
    ++checks;
    return healthy.load();
  });
  CHECK(watchdog.ping_interval() == std::chrono::milliseconds(20));
  watchdog.start();
  CHECK(listener.wait_for("WATCHDOG=1", 2000));
  CHECK(listener.wait_for("WATCHDOG=1", 2000));
  healthy = false;
  // Wait (by event, not by a fixed time) until the watchdog has checked an unhealthy state,
  // then no ping may arrive: drain, and require silence over several intervals of checks.
  const int seen_checks = checks.load();
  while (watchdog.missed() == 0) std::this_thread::yield();
  while (listener.receive(0)) {}
  const auto pings_before = watchdog.pings();
  while (checks.load() < seen_checks + 5) std::this_thread::yield();
  CHECK(watchdog.pings() == pings_before);
  CHECK_FALSE(listener.receive(0));
  healthy = true;
  CHECK(listener.wait_for("WATCHDOG=1", 2000));
  watchdog.stop();
}

TEST_CASE("log levels map to syslog priorities; JOURNAL_STREAM must name our stderr", "[logging]") {
  CHECK(syslog_priority("debug") == 7);
  CHECK(syslog_priority("info") == 6);
  CHECK(syslog_priority("warning") == 4);
  CHECK(syslog_priority("error") == 3);
  CHECK(syslog_priority("critical") == 2);
  CHECK(is_log_level("off"));
  CHECK_FALSE(is_log_level("verbose"));
  CHECK(journal_stream_matches("8:1234", 8, 1234));
  CHECK_FALSE(journal_stream_matches("8:1234", 8, 1235));
  CHECK_FALSE(journal_stream_matches("8-1234", 8, 1234));
  CHECK_FALSE(journal_stream_matches("8:12x", 8, 12));
  CHECK_FALSE(journal_stream_matches(nullptr, 8, 1234));
  CHECK_FALSE(set_log_level("loud").empty());
  CHECK(set_log_level("warn").empty());
  CHECK(log_level() == "warning");
  set_log_level("info");
}
