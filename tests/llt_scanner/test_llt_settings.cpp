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
