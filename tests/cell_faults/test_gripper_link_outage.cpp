// The gripper link rides out a Modbus outage (the fix behind test_fault_modbus_down): against the
// simulated coupler on loopback, stopped and started again on the same port. A command sent while
// the link is down succeeds once the driver has reconnected; a vacuum wait does not count the
// outage; readings without fresh inputs are not "connected"; an outage longer than the ride-out
// is a DeviceError. Deadlines only bound waits; nothing here asserts a speed.
#include <catch2/catch.hpp>
#include <chrono>
#include <thread>

#include "core/common/error.h"
#include "daemon/devices/gripper_link.h"
#include "sim_hal/modbus/modbus_server.h"
#include "tests/gripper_io/rig.h"

using namespace pelletcell;
using namespace std::chrono_literals;

namespace {

const GripperIoMap kMap;

// Stops the server now and starts it again on the same port after `down`.
std::thread outage(sim::ModbusGripperServer& server, std::chrono::milliseconds down) {
  server.stop();
  return std::thread([&server, down] {
    std::this_thread::sleep_for(down);
    server.start();
  });
}

}  // namespace

TEST_CASE("gripper link: a command during an outage goes through after the reconnect", "[faults][gripper]") {
  sim::ModbusGripperServer server{sim::ModbusServerSettings{}};
  server.start();
  devices::GripperLink link(nullptr, 3000);
  link.configure(test::driver_settings(server.port()));
  link.activate();
  REQUIRE(test::wait_until([&] { return link.reading().connected; }));
  link.set_vacuum(true);
  REQUIRE(server.coil(kMap.coil_vacuum_on));

  std::thread restart = outage(server, 400ms);
  REQUIRE(test::wait_until([&] { return !link.status().connected; }));
  // Down: the driver reads no inputs; that must not look like "no part".
  CHECK_FALSE(link.reading().connected);
  CHECK_NOTHROW(link.set_vacuum(false));  // retried until the link is back
  restart.join();
  CHECK_FALSE(server.coil(kMap.coil_vacuum_on));
  CHECK(link.status().connections >= 2);
  link.deactivate();
}

TEST_CASE("gripper link: an outage does not count against the vacuum wait", "[faults][gripper]") {
  sim::ModbusServerSettings settings;
  settings.world = false;  // the inputs are the test's
  sim::ModbusGripperServer server{settings};
  server.set_discrete_input(kMap.input_vacuum_ok, true);
  server.start();
  devices::GripperLink link(nullptr, 3000);
  link.configure(test::driver_settings(server.port()));
  link.activate();
  REQUIRE(test::wait_until([&] { return link.reading().vacuum_ok; }));

  std::thread restart = outage(server, 400ms);
  REQUIRE(test::wait_until([&] { return !link.reading().connected; }));
  // 50 ms is far shorter than the outage: only a wait that pauses while the link is down sees
  // the vacuum that the coupler reports again afterwards.
  CHECK(link.wait_vacuum_ok(50));
  restart.join();
  link.deactivate();
}

TEST_CASE("gripper link: an outage longer than the ride-out is a DeviceError naming the cause", "[faults][gripper]") {
  sim::ModbusGripperServer server{sim::ModbusServerSettings{}};
  server.start();
  devices::GripperLink link(nullptr, 200);
  link.configure(test::driver_settings(server.port()));
  link.activate();
  REQUIRE(test::wait_until([&] { return link.reading().connected; }));
  server.stop();
  REQUIRE(test::wait_until([&] { return !link.status().connected; }));
  try {
    link.set_vacuum(true);
    FAIL("set_vacuum succeeded with the coupler down");
  } catch (const DeviceError& e) {
    CHECK_THAT(e.what(), Catch::Contains("vacuum_on") && Catch::Contains("not connected"));
  }
  CHECK_FALSE(link.wait_vacuum_ok(20));  // bounded: timeout plus ride-out
  link.deactivate();
}
