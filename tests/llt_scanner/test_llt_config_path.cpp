// The cell description and the llt driver meet: config/real-cell.example.yaml, edited only where
// Aravis's fake GigE camera differs from a scanCONTROL (address, vendor, a container layout that
// fits its test image, free register words), is parsed by the real loader and handed to the
// daemon's calls (scanner::settings_from -> make_profile_source; and the device factory
// devices::make_cell_devices). What the config says must arrive at the fake over real GVCP
// (registers and features read back) and the profiles must decode as the config's layout says.
#include <catch2/catch.hpp>

#include <chrono>
#include <fstream>
#include <iterator>
#include <thread>

#include "core/config/config_loader.h"
#include "hal/llt_scanner/llt_profile_source.h"
#include "tests/support/fake_gige_camera.h"
#ifdef PELLETCELL_TEST_DEVICES
#include "daemon/devices/real_cell_devices.h"
#endif

namespace pelletcell::scanner {
namespace {

using test::fake_camera_mono16;
using test::FakeGigECamera;

constexpr std::uint32_t kPoints = 64, kRows = 8;
constexpr std::uint32_t kWidthPx = (2 * kPoints * 2 + 16) / 2;  // x, z and the stamp: 136 Mono16 pixels
constexpr std::uint32_t kExposureReg = 0x8000, kIdleReg = 0x8004, kTriggerReg = 0x8008, kLaserReg = 0x800c;

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  REQUIRE(at != std::string::npos);
  REQUIRE(text.find(from, at + 1) == std::string::npos);
  return text.replace(at, from.size(), to);
}

// The example real cell with the scanner pointed at the fake.
CellConfig fake_cell() {
  std::ifstream file(PELLETCELL_SOURCE_DIR "/config/real-cell.example.yaml");
  REQUIRE(file.is_open());
  std::string text((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  text = replaced(text, "address: 192.168.10.20", "address: 127.0.0.1");
  text = replaced(text, "points_per_profile: 1280", "points_per_profile: 64");
  text = replaced(text, "expected_vendor: MICRO-EPSILON", "expected_vendor: aravis");  // case-insensitive
  text = replaced(text, "transfer_mode: partial_xz", "transfer_mode: container");
  text = replaced(text, "trigger_value: -1", "trigger_value: 7");
  text = replaced(text, "laser_power_value: -1", "laser_power_value: 0x3");
  // The fake's Mono16 pixels are little-endian.
  text = replaced(text, "byte_order: big_endian, profiles_per_container: 32", "byte_order: little_endian, profiles_per_container: 8");
  text = replaced(text, "packet_size: 8000", "packet_size: 1000");
  text = replaced(text, "heartbeat_timeout_ms: 3000", "heartbeat_timeout_ms: 0");
  text = replaced(text, "exposure: 0xf0f0081c, idle: 0xf0f00800, trigger: 0xf0f00830, laser_power: 0xf0f00824",
                  "exposure: 0x8000, idle: 0x8004, trigger: 0x8008, laser_power: 0x800c");
  return parse_cell_config(text, "real-cell-on-fake.yaml");
}

std::uint32_t fake_register(const FakeGigECamera& fake, std::uint32_t address) {
  std::uint32_t value = 0;
  REQUIRE(arv_fake_camera_read_register(fake.registers(), address, &value));
  return value;
}

// What the config asked for, as the fake's registers hold it.
void check_written(const FakeGigECamera& fake) {
  CHECK(fake_register(fake, kExposureReg) == 50);   // scanner.exposure_us 500 in 10 us steps
  CHECK(fake_register(fake, kIdleReg) == 150);      // 500 Hz: 2000 us period - 500 us
  CHECK(fake_register(fake, kTriggerReg) == 7);     // scanner.llt.trigger_value
  CHECK(fake_register(fake, kLaserReg) == 3);       // scanner.llt.laser_power_value
  CHECK(fake_register(fake, ARV_FAKE_CAMERA_REGISTER_WIDTH) == kWidthPx);
  CHECK(fake_register(fake, ARV_FAKE_CAMERA_REGISTER_HEIGHT) == kRows);  // profiles_per_container
  CHECK(fake_register(fake, ARV_FAKE_CAMERA_REGISTER_PIXEL_FORMAT) == ARV_PIXEL_FORMAT_MONO_16);
  CHECK((fake_register(fake, 0x0d04) & 0xFFFFu) == 1000);  // SCPS0 packet size: scanner.llt.packet_size
}

template <class Pred>
bool wait_until(Pred pred, double timeout_ms) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(static_cast<long>(timeout_ms));
  while (!pred()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

}  // namespace

TEST_CASE("llt config path: the cell description configures the driver, profiles decode by its layout",
          "[llt][aravis][config][integration]") {
  const CellConfig cell = fake_cell();
  FakeGigECamera fake({"127.0.0.1", "LLTCFG01", ""});
  REQUIRE(arv_fake_camera_write_register(fake.registers(), ARV_FAKE_CAMERA_REGISTER_ACQUISITION_FRAME_PERIOD_US, 10000));
  // As the daemon's device factory does (daemon/devices/real_cell_devices.cpp).
  std::unique_ptr<ProfileSource> source = make_profile_source(settings_from(cell.scanner));
  source->activate();
  REQUIRE(wait_for_state(*source, ScannerState::connected, 15000));
  check_written(fake);
  source->start_acquisition();
  REQUIRE(wait_until([&] { return source->status().profiles >= 4 * kRows; }, 20000));
  source->stop_acquisition();
  const std::vector<Profile> profiles = source->take_profiles();
  REQUIRE(profiles.size() >= 4 * kRows);
  CHECK(profiles.size() % kRows == 0);
  CHECK(source->status().frames_bad == 0);
  // x then z (container.fields), little-endian: row r of frame f holds the fake's ramp.
  std::size_t bad = 0;
  for (std::size_t c = 0; c + kRows <= profiles.size(); c += kRows) {
    const std::uint64_t frame = (256ull * profiles[c].x_raw[0]) % 65535ull;  // the frame whose ramp starts there
    for (std::uint32_t r = 0; r < kRows; ++r) {
      for (std::uint32_t i = 0; i < kPoints; ++i) {
        bad += profiles[c + r].x_raw[i] != fake_camera_mono16(i, r, frame, 10000);
        bad += profiles[c + r].z_raw[i] != fake_camera_mono16(kPoints + i, r, frame, 10000);
      }
    }
  }
  CHECK(bad == 0);
  source->deactivate();
}

#ifdef PELLETCELL_TEST_DEVICES
TEST_CASE("llt config path: the daemon's device factory builds the llt source from driver: llt",
          "[llt][aravis][config][integration]") {
  CellConfig cell = fake_cell();
  cell.robot.rsi_listen_address = "127.0.0.1";
  cell.robot.rsi_port = 0;        // ephemeral: no robot in this test, the RSI server only binds
  cell.gripper.address = "127.0.0.1";
  cell.gripper.port = 9;          // nothing there: the gripper link retries, the scanner does not care
  FakeGigECamera fake({"127.0.0.1", "LLTCFG02", ""});
  devices::DevicesOptions options;
  options.realtime = false;
  const std::unique_ptr<devices::RealCellDevices> cell_devices = devices::make_cell_devices(cell, options);
  REQUIRE(wait_until([&] { return cell_devices->status().scanner.state == ScannerState::connected; }, 15000));
  check_written(fake);
  cell_devices->deactivate();
  CHECK(cell_devices->status().scanner.state == ScannerState::inactive);
}
#endif

}  // namespace pelletcell::scanner
