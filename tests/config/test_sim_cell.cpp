// The shipped default cell loads, and its values arrive in the struct.
#include <cstdlib>

#include "tests/config/sim_cell_text.h"

using namespace pelletcell;
using namespace pelletcell::test;

TEST_CASE("sim-cell.yaml loads into the struct", "[config]") {
  const CellConfig config = load_cell_config(sim_cell_path());
  CHECK(config.source_path == sim_cell_path());

  CHECK(config.pellet.diameter_mm == 12.0);
  CHECK(config.pellet.length_mm == 16.0);

  CHECK(config.bin.x_min_mm == 440);
  CHECK(config.bin.x_max_mm == 560);
  CHECK(config.bin.y_min_mm == -40);
  CHECK(config.bin.y_max_mm == 40);
  CHECK(config.bin.floor_z_mm == 100);
  CHECK(config.bin.wall_height_mm == 60);
  CHECK(config.bin.floor_removal_mm == 0.5);

  REQUIRE(config.tubes.mouths_base_mm.size() == 6);
  for (std::size_t i = 0; i < 6; ++i) {
    CHECK(config.tubes.mouths_base_mm[i].x() == 700);
    CHECK(config.tubes.mouths_base_mm[i].y() == -60 + 24.0 * static_cast<double>(i));
    CHECK(config.tubes.mouths_base_mm[i].z() == 180);
  }
  CHECK(config.tubes.inner_diameter_mm == 12.6);
  CHECK(config.tubes.capacity == 20);
}

TEST_CASE("sim-cell.yaml scanner section", "[config]") {
  const ScannerSpec s = load_cell_config(sim_cell_path()).scanner;
  CHECK(s.model == "scanCONTROL 29xx-100");
  CHECK(s.points_per_profile == 1280);
  CHECK(s.profile_rate_hz == 500);
  CHECK(s.exposure_us == 500);
  CHECK(s.z_min_mm == 190);
  CHECK(s.z_max_mm == 290);
  CHECK(s.fan_half_angle_deg == 11.3);
  CHECK(s.detector_p_sensor_mm == Eigen::Vector3d(0, 90, 0));
  CHECK(s.max_incidence_deg == 80);
  CHECK(s.noise_sigma_mm == 0.012);
  CHECK(s.outlier_probability == 0.0005);
  CHECK(s.clock_drift_ppm == 20);
  CHECK(s.clock_offset_s == 37.5);
  CHECK(s.T_flange_sensor.z_mm == 60);
  CHECK(s.T_flange_sensor.x_mm == 0);
  CHECK(s.T_flange_sensor.c_deg == 0);
  // Rotated so the laser line (sensor x) spans the bin's 80 mm side and the sweep runs along x.
  CHECK(s.T_flange_sensor.a_deg == 90);
  CHECK(s.max_mount_deviation == 0.02);
  // The fan covers about 100 mm of line at the middle of the range, as the datasheet says.
  const double line_at_250 = 2 * 250 * std::tan(deg_to_rad(s.fan_half_angle_deg));
  CHECK(line_at_250 == Approx(100).margin(1));
}

TEST_CASE("sim-cell.yaml robot section", "[config]") {
  const RobotSpec r = load_cell_config(sim_cell_path()).robot;
  CHECK(r.rsi_listen_address == "127.0.0.1");
  CHECK(r.rsi_port == 49152);
  CHECK(r.sentype == "ImFree");
  CHECK(r.cycle_ms == 4);
  CHECK(r.link_lost_cycles == 50);
  CHECK(r.rsi_timeout_cycles == 100);
  CHECK(r.absolute_corrections);
  CHECK(r.max_speed_mm_s == 250);
  CHECK(r.max_accel_mm_s2 == 1000);
  CHECK(r.max_jerk_mm_s3 == 10000);
  CHECK(r.max_angular_speed_deg_s == 45);
  CHECK(r.max_angular_accel_deg_s2 == 180);
  CHECK(r.max_angular_jerk_deg_s3 == 1800);
  CHECK(r.max_step_mm == 2.0);
  CHECK(r.max_correction_mm == 800);
  CHECK(r.max_correction_deg == 100);
  CHECK(r.workspace.x_min_mm == 300);
  CHECK(r.workspace.x_max_mm == 800);
  CHECK(r.workspace.y_min_mm == -300);
  CHECK(r.workspace.y_max_mm == 300);
  CHECK(r.workspace.z_min_mm == 100);
  CHECK(r.workspace.z_max_mm == 700);
  CHECK(r.home.x_mm == 500);
  CHECK(r.home.z_mm == 500);
  CHECK(r.home.c_deg == 180);
  CHECK(r.rsi_start.x_mm == r.home.x_mm);
  CHECK(r.rsi_start.c_deg == r.home.c_deg);
  // Home looks straight down: the flange z axis maps to base -z.
  const Eigen::Vector3d z_flange_in_base = to_isometry(r.home).linear().col(2);
  CHECK(z_flange_in_base.z() == Approx(-1.0));
}

TEST_CASE("sim-cell.yaml gripper, camera and classification", "[config]") {
  const CellConfig config = load_cell_config(sim_cell_path());
  const GripperIoMap& g = config.gripper;
  CHECK(g.address == "127.0.0.1");
  CHECK(g.port == 1502);
  CHECK(g.unit_id == 1);
  CHECK(g.timeout_ms == 500);
  CHECK(g.tool == "vacuum");
  CHECK(g.coil_vacuum_on == 0);
  CHECK(g.coil_blow_off == 1);
  CHECK(g.coil_open == 2);
  CHECK(g.coil_close == 3);
  CHECK(g.input_vacuum_ok == 0);
  CHECK(g.input_part_present == 1);
  CHECK(g.input_open_reached == 2);
  CHECK(g.input_closed_reached == 3);
  CHECK(g.register_vacuum_mbar == 0);
  CHECK(g.vacuum_ok_mbar == 600);
  CHECK(g.cup_diameter_mm == 8);
  CHECK(g.cup_max_tilt_deg == 30);
  CHECK(g.watchdog_register == -1);
  CHECK(g.watchdog_time_ms == 0);
  CHECK(g.watchdog_unit_ms == 100);
  CHECK(g.T_flange_tcp.x_mm == 80);
  CHECK(g.T_flange_tcp.z_mm == 150);
  CHECK(g.T_flange_tcp.c_deg == 0);

  const CameraSpec& c = config.camera;
  CHECK_FALSE(c.enabled);
  CHECK(c.width_px == 1280);
  CHECK(c.height_px == 1024);
  CHECK(c.fx_px == 1400);
  CHECK(c.fy_px == 1400);
  CHECK(c.cx_px == 640);
  CHECK(c.cy_px == 512);
  CHECK(c.T_base_camera.z_mm == 900);
  CHECK(c.T_base_camera.c_deg == 180);

  CHECK(config.classification.standing_max_tilt_deg == 15);
  CHECK(config.classification.lying_min_tilt_deg == 75);
}

TEST_CASE("sim-cell.yaml scanner source, picking policy and daemon", "[config]") {
  const CellConfig config = load_cell_config(sim_cell_path());
  CHECK(config.scanner.driver == "sim");
  CHECK(config.scanner.address == "127.0.0.1");
  CHECK(config.scanner.port == 32001);
  CHECK(config.scanner.time_offset_ms == -2.5);
  const PickingPolicy& p = config.picking;
  CHECK(p.scan_speed_mm_s == 100);
  CHECK(p.approach_distance_mm == 30);
  CHECK(p.approach_speed_mm_s == 50);
  CHECK(p.transfer_height_mm == 300);
  CHECK(p.tube_release_height_mm == 5);
  CHECK(p.vacuum_timeout_ms == 400);
  CHECK(p.max_attempts == 3);
  CHECK(p.retry_shift_mm == 1.5);
  CHECK(p.max_recovery_scans == 2);
  CHECK(p.max_picks_per_scan == 0);
  CHECK(config.daemon.state_dir == "/var/lib/pelletcell");
  CHECK(config.daemon.socket_path == "/run/pelletcell/pelletcelld.sock");
  CHECK(config.daemon.socket_group == "pelletcell");
  CHECK(config.daemon.log_level == "info");
}

TEST_CASE("a scanner driver or log level outside the list is refused by name", "[config]") {
  std::string text = sim_cell_text();
  const std::string driver = replaced(text, "driver: sim ", "driver: usb ");
  CHECK_THROWS_WITH(parse_cell_config(driver, "cell.yaml"), Catch::Contains("scanner.driver"));
  const std::string level = replaced(text, "log_level: info ", "log_level: loud ");
  CHECK_THROWS_WITH(parse_cell_config(level, "cell.yaml"), Catch::Contains("daemon.log_level"));
}

TEST_CASE("parse_cell_config of the same text gives the same config as loading", "[config]") {
  const CellConfig parsed = parse_cell_config(sim_cell_text(), "inline.yaml");
  CHECK(parsed.source_path == "inline.yaml");
  CHECK(parsed.robot.rsi_port == load_cell_config(sim_cell_path()).robot.rsi_port);
}

TEST_CASE("relative corrections and a 12 ms cycle are accepted", "[config]") {
  std::string text = replaced(sim_cell_text(), "corrections: absolute", "corrections: relative");
  text = replaced(text, "cycle_ms: 4 ", "cycle_ms: 12");
  text = replaced(text, "max_step: 2.0", "max_step: 3.0");  // 250 mm/s * 12 ms = 3 mm
  const RobotSpec r = parse_cell_config(text, "cell.yaml").robot;
  CHECK_FALSE(r.absolute_corrections);
  CHECK(r.cycle_ms == 12);
}

TEST_CASE("default_config_path honours PELLETCELL_CONFIG, else the source tree", "[config]") {
  ::unsetenv("PELLETCELL_CONFIG");
  CHECK(default_config_path() == sim_cell_path());
  ::setenv("PELLETCELL_CONFIG", "/somewhere/else.yaml", 1);
  CHECK(default_config_path() == "/somewhere/else.yaml");
  ::setenv("PELLETCELL_CONFIG", "", 1);
  CHECK(default_config_path() == sim_cell_path());
  ::unsetenv("PELLETCELL_CONFIG");
}
