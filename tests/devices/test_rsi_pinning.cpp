// The daemon applies robot.rsi_cpu / rsi_standby_cpu / rsi_standby_reply: devices built as
// pelletcelld builds them (make_cell_devices from a parsed cell file) against the simulated
// robot over UDP. The kernel's record of each driver thread's CPUs is the truth; the devices'
// status and the `status` JSON the operator sees must say the same.
#include <catch2/catch.hpp>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "daemon/devices/real_cell_devices.h"
#include "daemon/operator/devices_json.h"
#include "tests/config/sim_cell_text.h"
#include "tests/devices/devices_test_support.h"
#include "tests/kuka_rsi/thread_affinity.h"

using namespace devices_test;

namespace {

struct DaemonRsi {
  explicit DaemonRsi(const std::string& cell_text) : cell(parse_cell_config(cell_text, "sim-cell.yaml")) {
    cell.robot.rsi_port = 0;  // ephemeral (rsi_port() tells which)
    // Ports nobody listens on: the gripper and scanner links stay down, which the RSI link does
    // not care about.
    cell.gripper.port = free_port(SOCK_STREAM);
    cell.scanner.port = free_port(SOCK_STREAM);
    devices = make_cell_devices(cell, DevicesOptions{});
    robot = std::make_unique<sim::SimRobot>(sim_robot_config(cell.robot, devices->rsi_port()));
    robot->start();
  }
  ~DaemonRsi() {
    devices->deactivate();
    robot->stop();
  }
  bool active() {
    return wait_until([&] { return devices->status().rsi.driver.state == rsi::RsiState::active; }, 10.0);
  }
  CellConfig cell;
  std::unique_ptr<RealCellDevices> devices;
  std::unique_ptr<sim::SimRobot> robot;
};

std::string cell_text(int rsi_cpu, bool standby, int standby_cpu) {
  using pelletcell::test::with_value;
  std::string text = pelletcell::test::sim_cell_text();
  text = with_value(text, "rsi_cpu", std::to_string(rsi_cpu));
  text = with_value(text, "rsi_standby_reply", standby ? "true" : "false");
  return with_value(text, "rsi_standby_cpu", std::to_string(standby_cpu));
}

}  // namespace

TEST_CASE("the daemon's RSI driver runs pinned as the cell config says, and its status shows it") {
  const auto cpus = rsi_test::two_usable_cpus();
  if (!cpus) {
    WARN("fewer than two usable CPUs: nothing to pin apart");
    return;
  }
  for (const auto& [rsi_cpu, standby_cpu] : {*cpus, std::pair{cpus->second, cpus->first}}) {
    CAPTURE(rsi_cpu, standby_cpu);
    DaemonRsi rig(cell_text(rsi_cpu, true, standby_cpu));
    REQUIRE(rig.active());
    CHECK(rsi_test::allowed_cpus_of_thread("rsi") == std::to_string(rsi_cpu));
    CHECK(rsi_test::allowed_cpus_of_thread("rsi-standby") == std::to_string(standby_cpu));

    const rsi::RsiStatus driver = rig.devices->status().rsi.driver;
    CHECK(driver.pinned);
    CHECK(driver.standby_running);
    CHECK(driver.standby_pinned);

    const auto json = nlohmann::json::parse(daemon::devices_status_json(rig.devices->status()));
    const auto& rsi = json.at("rsi");
    CHECK(rsi.at("cpu") == rsi_cpu);
    CHECK(rsi.at("pinned") == true);
    CHECK(rsi.at("standby_running") == true);
    CHECK(rsi.at("standby_cpu") == standby_cpu);
    CHECK(rsi.at("standby_pinned") == true);
    CHECK(rsi.contains("late_replies"));
    CHECK(rsi.contains("standby_replies"));

    // And it moves the robot as before.
    Eigen::Isometry3d goal = rig.devices->tcp_pose();
    goal.translation().z() += 10;
    rig.devices->move_linear(goal, 100);
    CHECK(translation_distance_mm(to_isometry(rig.robot->tcp_pose()) * to_isometry(rig.cell.gripper.T_flange_tcp),
                                  goal) <= 0.1);
  }
}

TEST_CASE("the daemon's RSI driver unpinned, standby off: the status says so") {
  DaemonRsi rig(cell_text(-1, false, -1));
  REQUIRE(rig.active());
  CHECK(rsi_test::allowed_cpus_of_thread("rsi") == rsi_test::allowed_cpus_of_process());
  CHECK(rsi_test::allowed_cpus_of_threads_named("rsi-standby").empty());
  const auto rsi = nlohmann::json::parse(daemon::devices_status_json(rig.devices->status())).at("rsi");
  CHECK(rsi.at("cpu") == -1);
  CHECK(rsi.at("pinned") == false);
  CHECK(rsi.at("standby_running") == false);
  CHECK(rsi.at("standby_pinned") == false);
}
