// The llt source's settings: derived from the cell description, and every bad value refused with
// a ConfigError before anything is opened. (The driver through the real transport:
// test_llt_aravis.cpp.)
#include <catch2/catch.hpp>

#include "core/common/error.h"
#include "hal/llt_scanner/llt_profile_source.h"

using namespace pelletcell;
using namespace pelletcell::scanner;

TEST_CASE("llt settings from the cell description", "[llt][settings]") {
  ScannerSpec spec;  // 1280 points, 500 Hz, 500 us
  const LltSettings llt = llt_settings_from(spec);
  CHECK(llt.format.kind == llt::PayloadKind::partial_xz);
  CHECK(llt.format.points == 1280);
  CHECK(llt.exposure_us == 500);
  CHECK(llt.idle_us == Approx(1500));  // 1 / (500 + 1500 us) = 500 Hz
  spec.profile_rate_hz = 2000;
  spec.exposure_us = 100;
  CHECK(llt_settings_from(spec).idle_us == Approx(400));
  spec.exposure_us = 600;  // longer than the 500 us period
  CHECK_THROWS_WITH(llt_settings_from(spec), Catch::Contains("does not fit in one profile period"));
  spec.exposure_us = 100;
  spec.points_per_profile = 0;
  CHECK_THROWS_AS(llt_settings_from(spec), ConfigError);
  ProfileSourceSettings settings = settings_from(ScannerSpec{});
  CHECK(settings.points_per_profile == 1280);
  CHECK(settings.profile_rate_hz == 500);
  CHECK(llt_settings_from(settings).idle_us == Approx(1500));
}

TEST_CASE("llt source refuses bad settings", "[llt][settings]") {
  const LltSettings defaults;
  CHECK_NOTHROW(check_llt_settings(defaults));
  CHECK(llt_register_steps(500, "exposure") == 50);  // 10 us steps, rounded
  CHECK(llt_register_steps(1504.9, "idle") == 150);
  CHECK_THROWS_WITH(llt_register_steps(1e12, "idle"), Catch::Contains("does not fit the register"));
  CHECK_THROWS_AS(llt_register_steps(-20, "idle"), ConfigError);
  if (!llt_driver_available()) {
    CHECK_THROWS_WITH(make_llt_profile_source(defaults), Catch::Contains("built without Aravis"));
    return;
  }
  LltSettings llt;
  llt.format.kind = llt::PayloadKind::container;
  llt.format.container.timestamp = false;
  CHECK_THROWS_WITH(make_llt_profile_source(llt), Catch::Contains("timestamp flag"));
  llt.format.container.timestamp = true;
  llt.format.container.fields = {llt::ContainerField::x};
  CHECK_THROWS_WITH(make_llt_profile_source(llt), Catch::Contains("exactly one z"));
  llt = defaults;
  llt.exposure_us = 0;
  CHECK_THROWS_AS(make_llt_profile_source(llt), ConfigError);
  llt = defaults;
  llt.pool_buffers = 1;
  CHECK_THROWS_AS(make_llt_profile_source(llt), ConfigError);
  llt = defaults;
  llt.format.points = 3;  // partial x/z: the timestamp block needs 4 points
  CHECK_THROWS_AS(make_llt_profile_source(llt), ConfigError);

  auto source = make_llt_profile_source(defaults);
  CHECK(source->status().state == ScannerState::unconfigured);
  CHECK_THROWS_AS(source->activate(), ConfigError);
  ProfileSourceSettings settings;
  settings.driver = "llt";
  CHECK_THROWS_WITH(source->configure(settings), Catch::Contains("address is empty"));
  settings.address = "127.0.0.1";
  settings.timeout_ms = 0;
  CHECK_THROWS_AS(source->configure(settings), ConfigError);
  settings.timeout_ms = 1000;
  settings.driver = "sim";
  CHECK_THROWS_AS(source->configure(settings), ConfigError);
  settings.driver = "llt";
  source->configure(settings);
  CHECK(source->status().state == ScannerState::inactive);
}

namespace {

void check_same(const LltSettings& a, const LltSettings& b) {
  CHECK(a.expected_vendor == b.expected_vendor);
  CHECK(a.format.kind == b.format.kind);
  CHECK(a.format.points == b.format.points);
  CHECK(a.format.reflection == b.format.reflection);
  CHECK(a.format.container.fields == b.format.container.fields);
  CHECK(a.format.container.timestamp == b.format.container.timestamp);
  CHECK(a.format.container.little_endian == b.format.container.little_endian);
  CHECK(a.profiles_per_container == b.profiles_per_container);
  CHECK(a.exposure_us == b.exposure_us);
  CHECK(a.idle_us == Approx(b.idle_us));
  CHECK(a.trigger_value == b.trigger_value);
  CHECK(a.laser_power_value == b.laser_power_value);
  CHECK(a.rearrangement_value == b.rearrangement_value);
  CHECK(a.transmission_feature == b.transmission_feature);
  CHECK(a.transmission_value == b.transmission_value);
  CHECK(a.packet_size == b.packet_size);
  CHECK(a.heartbeat_timeout_ms == b.heartbeat_timeout_ms);
  CHECK(a.registers.exposure == b.registers.exposure);
  CHECK(a.registers.idle == b.registers.idle);
  CHECK(a.registers.trigger == b.registers.trigger);
  CHECK(a.registers.laser_power == b.registers.laser_power);
  CHECK(a.registers.rearrangement == b.registers.rearrangement);
  CHECK(a.registers.heartbeat_timeout == b.registers.heartbeat_timeout);
  CHECK(a.aravis_buffers == b.aravis_buffers);
  CHECK(a.pool_buffers == b.pool_buffers);
  CHECK(a.stream_timeout_ms == b.stream_timeout_ms);
}

}  // namespace

TEST_CASE("llt settings: the cell description's defaults are the driver's", "[llt][settings]") {
  // Two sets of defaults (core's LltSpec, the driver's LltSettings) for the same sensor: they must
  // not drift apart, or a cell file written from cell_config.h would change the driver.
  LltSettings expected;
  expected.idle_us = 1500;  // 500 Hz, 500 us
  check_same(llt_settings_from(ScannerSpec{}), expected);
}

TEST_CASE("llt settings: every scanner.llt key reaches the driver's settings", "[llt][settings]") {
  ScannerSpec spec;
  spec.points_per_profile = 640;
  spec.profile_rate_hz = 1000;
  spec.exposure_us = 200;
  LltSpec& llt = spec.llt;
  llt.expected_vendor = "";
  llt.transfer_mode = "container";
  llt.reflection = 2;
  llt.transmission_feature = "TransferMode";
  llt.transmission_value = "Container";
  llt.trigger_value = 0;  // 0 is written; only -1 is not
  llt.laser_power_value = 0xFFFFFFFF;
  llt.rearrangement_value = 0x123;
  llt.container.fields = {"skip", "z", "x"};
  llt.container.little_endian = true;
  llt.container.profiles_per_container = 16;
  llt.packet_size = 8000;
  llt.heartbeat_timeout_ms = 3000;
  llt.stream_timeout_ms = 250;
  llt.aravis_buffers = 4;
  llt.pool_buffers = 64;
  llt.registers = {0x100, 0x104, 0x108, 0x10c, 0x110, 0x114};

  LltSettings expected;
  expected.expected_vendor = "";
  expected.format.kind = llt::PayloadKind::container;
  expected.format.points = 640;
  expected.format.reflection = 2;
  expected.format.container.fields = {llt::ContainerField::skip, llt::ContainerField::z, llt::ContainerField::x};
  expected.format.container.timestamp = true;
  expected.format.container.little_endian = true;
  expected.profiles_per_container = 16;
  expected.exposure_us = 200;
  expected.idle_us = 800;
  expected.trigger_value = 0;
  expected.laser_power_value = 0xFFFFFFFFu;
  expected.rearrangement_value = 0x123;
  expected.transmission_feature = "TransferMode";
  expected.transmission_value = "Container";
  expected.packet_size = 8000;
  expected.heartbeat_timeout_ms = 3000;
  expected.registers = {0x100, 0x104, 0x108, 0x10c, 0x110, 0x114};
  expected.aravis_buffers = 4;
  expected.pool_buffers = 64;
  expected.stream_timeout_ms = 250;
  check_same(llt_settings_from(spec), expected);
  // The daemon's path: cell description -> ProfileSourceSettings -> the llt source's settings.
  check_same(llt_settings_from(settings_from(spec)), expected);

  llt.trigger_value = -1;
  llt.transfer_mode = "full";
  const LltSettings unset = llt_settings_from(spec);
  CHECK_FALSE(unset.trigger_value.has_value());
  CHECK(unset.format.kind == llt::PayloadKind::full);
}

TEST_CASE("llt settings: values the loader would refuse are refused here too, by key", "[llt][settings]") {
  const auto refusal = [](auto edit) {
    ScannerSpec spec;
    edit(spec.llt);
    try {
      llt_settings_from(spec);
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    FAIL("expected a ConfigError");
    return std::string();
  };
  CHECK_THAT(refusal([](LltSpec& l) { l.transfer_mode = "stream"; }), Catch::StartsWith("scanner.llt.transfer_mode: 'stream'"));
  CHECK_THAT(refusal([](LltSpec& l) { l.container.fields = {"x", "y"}; }),
             Catch::StartsWith("scanner.llt.container.fields: 'y'"));
  CHECK_THAT(refusal([](LltSpec& l) { l.trigger_value = -2; }), Catch::StartsWith("scanner.llt.trigger_value: -2"));
  CHECK_THAT(refusal([](LltSpec& l) { l.rearrangement_value = 0x100000000LL; }),
             Catch::StartsWith("scanner.llt.rearrangement_value: 4294967296"));
  CHECK_THAT(refusal([](LltSpec& l) { l.packet_size = -1; }), Catch::StartsWith("scanner.llt.packet_size: -1"));
  CHECK_THAT(refusal([](LltSpec& l) { l.reflection = -1; }), Catch::StartsWith("scanner.llt.reflection: -1"));
  // The driver's own checks after the mapping (the layout must be decodable in container mode).
  CHECK_THAT(refusal([](LltSpec& l) {
               l.transfer_mode = "container";
               l.container.fields = {"x", "z", "z"};
             }),
             Catch::Contains("exactly one z"));
  CHECK_THAT(refusal([](LltSpec& l) { l.reflection = 4; }), Catch::Contains("reflection must be 0..3"));
  CHECK_THAT(refusal([](LltSpec& l) { l.pool_buffers = 1; }), Catch::Contains("pool_buffers must be >= 2"));
  CHECK_THAT(refusal([](LltSpec& l) { l.stream_timeout_ms = -1; }), Catch::Contains("stream_timeout_ms must be >= 0"));
}
