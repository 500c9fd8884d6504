// The scanner side of the simulated cell through the daemon's real sim ProfileSource: profiles
// come from the laser model at the robot's actual pose over the pile as it is, at the sensor's
// rate, and a scripted gap shows up as lost profiles (counter jump), never as a slower clock.
#include <catch2/catch.hpp>
#include <algorithm>
#include <thread>

#include "hal/llt_scanner/profile_source.h"
#include "rsi_arm.h"
#include "sim_hal/cell_server/cell_server.h"
#include "stepper_script.h"

using namespace pelletcell;
using namespace pelletcell::sim;
using namespace pelletcell::sim::testing;
using namespace std::chrono_literals;

namespace {

double median(std::vector<double> v) {
  REQUIRE_FALSE(v.empty());
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

}  // namespace

TEST_CASE("scanner stream: profiles at the robot's pose over the pile; a gap is lost profiles",
          "[cell_server][scanner][integration]") {
  const CellConfig config = sim_cell_config();
  RsiArm arm(config);
  SimCellSettings s = settings_from(config, test_pile(), 3);
  s.modbus_port = 0;
  s.scanner_port = 0;
  s.rsi_port = arm.port();
  // Due at once, so always before the acquisition below starts: it waits for the stream's first
  // profile and shows as a counter jump right after it. ("at 1.2" raced the start-up: on a
  // loaded machine the move and the connect took longer, the gap landed on the first profile,
  // where no client can see a jump, and lost was 7 short.)
  s.faults = parse_fault_script("at 0 scanner_gap 7\n", "test");
  SimCellServer server(std::move(s));
  server.start();
  arm.wait_for_session(1);

  // Flange pointing down at z 400 over pellet 1 (cap at z 116): the sensor is 60 mm below the
  // flange, so the cap is at range 224 mm and the floor (z 100) at 240 mm, both in 190..290.
  const Eigen::Isometry3d T_flange_tcp = to_isometry(config.gripper.T_flange_tcp);
  const Eigen::Isometry3d T_base_flange = to_isometry(KukaFrame{480, 0, 400, 0, 0, 180});
  arm.move_cup(T_base_flange * T_flange_tcp, 250);

  auto source = scanner::make_profile_source([&] {
    scanner::ProfileSourceSettings p = scanner::settings_from(config.scanner);
    p.port = server.scanner_port();
    return p;
  }());
  source->activate();
  REQUIRE(scanner::wait_for_state(*source, scanner::ScannerState::connected, 3000));
  source->start_acquisition();
  std::this_thread::sleep_for(600ms);  // ~300 profiles at 500 Hz
  source->stop_acquisition();
  std::this_thread::sleep_for(50ms);
  const auto profiles = source->take_profiles();
  const auto status = source->status();
  source->deactivate();
  server.stop();
  const SimCellStats stats = server.stats();

  REQUIRE(profiles.size() > 100);
  CHECK(stats.profiles_gapped == 7);
  // The stream starts at the scanner's counter 0 and the driver counts every jump after it.
  CHECK(profiles.front().stamp.counter == 0);
  CHECK(status.lost == profiles.back().stamp.counter + 1 - profiles.size());
  // Every jump is the gap or a slot the capture thread could not keep. Not an equality with the
  // simulator's miss count: slots it missed after the driver's last kept profile (the profiles
  // in flight when STOP was asked for are not kept) are counted there and seen by no client;
  // one of 3 runs under load failed the equality (output not kept; this is the window the code
  // leaves open).
  CHECK(status.lost >= stats.profiles_gapped);
  CHECK(status.lost <= stats.profiles_gapped + stats.profiles_missed);
  CHECK(status.frames_bad == 0);
  INFO("captured " << stats.profiles_captured << " missed " << stats.profiles_missed << " cpu us/profile "
                   << stats.capture_cpu_us_mean);

  // Centre rays (line x within 2 mm) see the cap, rays 30+ mm out see the floor.
  std::vector<double> centre, outer;
  for (const Profile& p : profiles) {
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (!p.valid(i)) continue;
      const double x = p.scaling.x_mm(p.x_raw[i]), z = p.scaling.z_mm(p.z_raw[i]);
      if (std::abs(x) < 2) centre.push_back(z);
      if (std::abs(x) > 30) outer.push_back(z);
    }
  }
  CHECK(median(centre) == Approx(224).margin(0.1));
  CHECK(median(outer) == Approx(240).margin(0.1));
}
