// The real pelletcelld as a process (fake devices: no cell needed): the notify messages on a
// test NOTIFY_SOCKET, the operator socket through pelletctl, shutdown and SIGTERM, a stale
// socket, a second daemon refused, a hung controller withholding the watchdog, and the unit file.
#include <catch2/catch.hpp>

#include <sys/stat.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "daemon/operator/operator_client.h"
#include "tests/daemon/notify_listener.h"
#include "tests/daemon/process_helpers.h"
#include "tests/daemon/temp_dir.h"

using namespace pelletcell::daemon;
using namespace pelletcell::daemon::test;
using nlohmann::json;

namespace {

struct RunningDaemon {
  TempDir dir;
  NotifyListener notify{dir.file("notify")};
  std::string socket = dir.file("d.sock");
  std::unique_ptr<Child> child;

  explicit RunningDaemon(std::vector<std::string> extra = {}, std::string watchdog_usec = "400000") {
    std::vector<std::string> argv{daemon_binary(), "--config", sim_config(), "--devices", "fake",
                                  "--state-dir", dir.file("state"), "--socket", socket, "--log-level", "debug"};
    argv.insert(argv.end(), extra.begin(), extra.end());
    std::vector<std::string> env{"NOTIFY_SOCKET=" + notify.path()};
    if (!watchdog_usec.empty()) env.push_back("WATCHDOG_USEC=" + watchdog_usec);
    child = std::make_unique<Child>(argv, env, dir.file("daemon.log"));
  }
  std::string log() const { return read_file(dir.file("daemon.log")); }
  RunResult ctl(const std::string& args) const {
    return run_command(pelletctl_binary() + " " + args + " --socket " + socket);
  }
};

}  // namespace

TEST_CASE("pelletcelld sends READY, STATUS per state, WATCHDOG and STOPPING; shutdown exits 0", "[daemon][process]") {
  RunningDaemon d;
  REQUIRE(d.notify.bound());
  const auto ready = d.notify.wait_for("READY=1", 10000);
  INFO(d.log());
  REQUIRE(ready);
  CHECK(std::filesystem::exists(d.socket));
  CHECK(d.notify.wait_for("WATCHDOG=1", 5000));

  const RunResult status = d.ctl("status --json");
  REQUIRE(status.code == 0);
  const json s = json::parse(status.out);
  CHECK(s["state"] == "idle");
  CHECK(s["devices"]["kind"] == "fake");

  OperatorClient watcher(d.socket);
  REQUIRE(watcher.call("events").ok);
  // start on an empty bin: scanning ... bin_empty, each a STATUS= line and an event.
  const RunResult start = d.ctl("start");
  CHECK(start.code == 0);
  CHECK_THAT(start.out, Catch::Contains("start: accepted"));
  CHECK(d.notify.wait_for("STATUS=bin_empty", 10000));
  CHECK_THAT(d.notify.seen(), Catch::Contains("STATUS=scanning"));
  std::vector<std::string> states;
  while (states.empty() || states.back() != "bin_empty") {
    const auto event = watcher.next(5000);
    REQUIRE(event);
    REQUIRE(event->is_event);
    const json e = json::parse(event->result_json);
    if (e["kind"] == "state") states.push_back(e["to"]);
  }
  CHECK(states.front() == "scanning");
  const json stats = json::parse(d.ctl("stats --json").out);
  CHECK(stats["scans"].get<int>() >= 1);
  CHECK(stats["inserted"] == 0);

  // A refused command: exit 1 with the controller's reason.
  const RunResult resume = d.ctl("resume");
  CHECK(resume.code == 1);
  CHECK_THAT(resume.out, Catch::Contains("not paused"));

  const RunResult down = d.ctl("shutdown");
  CHECK(down.code == 0);
  CHECK(d.notify.wait_for("STOPPING=1", 10000));
  CHECK(d.child->wait(10000) == std::optional<int>(0));
  CHECK_FALSE(std::filesystem::exists(d.socket));
  CHECK_THAT(d.log(), Catch::Contains("state idle -> scanning"));

  const RunResult gone = d.ctl("status");
  CHECK(gone.code == 1);
  CHECK_THAT(gone.out, Catch::Contains("not running"));
}

TEST_CASE("SIGTERM stops the daemon cleanly; a second daemon on the same socket is refused", "[daemon][process]") {
  RunningDaemon d;
  REQUIRE(d.notify.wait_for("READY=1", 10000));
  // The second one uses the first's socket path: it must refuse and leave the socket alone.
  TempDir other;
  Child second({daemon_binary(), "--config", sim_config(), "--devices", "fake", "--state-dir",
                other.file("state"), "--socket", d.socket},
               {}, other.file("second.log"));
  CHECK(second.wait(10000) == std::optional<int>(1));
  CHECK_THAT(read_file(other.file("second.log")), Catch::Contains("another daemon is listening"));
  CHECK(d.ctl("status").code == 0);

  d.child->signal(SIGTERM);
  CHECK(d.notify.wait_for("STOPPING=1", 10000));
  CHECK(d.child->wait(10000) == std::optional<int>(0));
  CHECK_FALSE(std::filesystem::exists(d.socket));
}

TEST_CASE("a SIGKILLed daemon's socket file is replaced by the next one", "[daemon][process]") {
  RunningDaemon first({}, "");
  REQUIRE(first.notify.wait_for("READY=1", 10000));
  first.child->signal(SIGKILL);
  first.child->wait(5000);
  REQUIRE(std::filesystem::exists(first.socket));
  Child next({daemon_binary(), "--config", sim_config(), "--devices", "fake", "--state-dir",
              first.dir.file("state"), "--socket", first.socket},
             {"NOTIFY_SOCKET=" + first.notify.path()}, first.dir.file("next.log"));
  REQUIRE(first.notify.wait_for("READY=1", 10000));
  CHECK_THAT(read_file(first.dir.file("next.log")), Catch::Contains("stale operator socket"));
  CHECK(first.ctl("status").code == 0);
  next.signal(SIGTERM);
  CHECK(next.wait(10000) == std::optional<int>(0));
}

TEST_CASE("a controller hung in a device call stops the watchdog pings", "[daemon][process][watchdog]") {
  RunningDaemon d({"--fake-hang-in-scan", "--hang-limit-s", "0.5"}, "200000");
  REQUIRE(d.notify.wait_for("READY=1", 10000));
  REQUIRE(d.notify.wait_for("WATCHDOG=1", 5000));
  REQUIRE(d.ctl("start").code == 0);
  REQUIRE(d.notify.wait_for("STATUS=scanning", 5000));
  // The scan never returns: after the hang limit the daemon logs and withholds the pings.
  bool withheld = false;
  for (int i = 0; i < 100 && !withheld; ++i) {
    d.notify.wait_for("STATUS=never", 100);
    withheld = d.log().find("withholding WATCHDOG=1") != std::string::npos;
  }
  REQUIRE(withheld);
  while (d.notify.receive(0)) {}
  // Pings are every 100 ms; a second of silence is ten missed pings.
  CHECK_FALSE(d.notify.wait_for("WATCHDOG=1", 1000));
  d.child->signal(SIGTERM);
  CHECK(d.child->wait(10000) == std::optional<int>(0));
}

TEST_CASE("under journald (JOURNAL_STREAM names stderr) lines carry syslog priorities", "[daemon][process][logging]") {
  TempDir dir;
  const std::string log = dir.file("journal.log");
  { std::ofstream touch(log); }
  struct stat info {};
  REQUIRE(stat(log.c_str(), &info) == 0);
  const std::string stream = "JOURNAL_STREAM=" + std::to_string(info.st_dev) + ":" + std::to_string(info.st_ino);
  NotifyListener notify(dir.file("notify"));
  Child daemon({daemon_binary(), "--config", sim_config(), "--devices", "fake", "--state-dir",
                dir.file("state"), "--socket", dir.file("d.sock")},
               {stream, "NOTIFY_SOCKET=" + notify.path()}, log);
  REQUIRE(notify.wait_for("READY=1", 10000));
  daemon.signal(SIGTERM);
  CHECK(daemon.wait(10000) == std::optional<int>(0));
  const std::string text = read_file(log);
  INFO(text);
  CHECK(text.rfind("<6>[pelletcelld] ", 0) == 0);           // info, no timestamp
  CHECK_THAT(text, Catch::Contains("\n<4>[pelletcelld] "));  // the fake-devices warning
}

TEST_CASE("bad arguments and a bad config give usage and bad-input exits", "[daemon][process]") {
  TempDir dir;
  CHECK(run_command(daemon_binary() + " --bogus").code == 2);
  CHECK(run_command(daemon_binary()).code == 2);
  CHECK(run_command(daemon_binary() + " --config " + sim_config() + " --log-level loud").code == 2);
  const RunResult missing = run_command(daemon_binary() + " --config " + dir.file("none.yaml"));
  CHECK(missing.code == 3);
}

TEST_CASE("systemd-analyze verify accepts the unit", "[daemon][systemd]") {
  if (run_command("command -v systemd-analyze").code != 0) {
    WARN("SKIPPED: systemd-analyze is not installed");
    return;
  }
  // The unit names the installed binary; verify a copy that names the built one.
  TempDir dir;
  std::string unit = read_file(std::string(PELLETCELL_SOURCE_DIR) + "/systemd/pelletcelld.service");
  const std::string installed = "/usr/local/bin/pelletcelld";
  REQUIRE(unit.find(installed) != std::string::npos);
  unit.replace(unit.find(installed), installed.size(), daemon_binary());
  const std::string copy = dir.file("pelletcelld.service");
  std::ofstream(copy) << unit;
  const RunResult verify = run_command("systemd-analyze verify " + copy);
  INFO(verify.out);
  // verify may warn about the machine (no pelletcell user, no /etc/pelletcell); it must not
  // complain about the unit itself.
  CHECK(verify.out.find("pelletcelld.service:") == std::string::npos);
  CHECK(verify.code == 0);
  CHECK_THAT(unit, Catch::Contains("Type=notify") && Catch::Contains("WatchdogSec=") &&
                       Catch::Contains("CAP_SYS_NICE") && !Catch::Contains("\nRestrictRealtime"));
}
