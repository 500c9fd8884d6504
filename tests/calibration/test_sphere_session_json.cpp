// The sphere session file: a simulated session survives the round trip, and every kind of bad
// input is a FileFormatError that says where, never a crash.
#include <catch2/catch.hpp>

#include "core/calibration/sphere_session_json.h"
#include "core/common/error.h"
#include "sim_hal/calibration/sphere_session_sim.h"
#include "sim_hal/scanner/laser_scanner_model.h"
#include "tests/calibration/session_file_checks.h"

using namespace pelletcell;

namespace {

const char* const kMinimal = R"({"format": "pelletcell-sphere-calibration", "version": 1,
  "sphere_radius_mm": 12.7,
  "profiles": [{"T_base_flange": {"x": 500, "y": 0, "z": 450, "a": 0, "b": 0, "c": 180},
                "points_xz_mm": [[0.5, 228.1], [-0.5, 228.2]], "station": 3}]})";

using test::replace;

void require_error(const std::string& text, const std::string& fragment) {
  test::require_file_error(parse_sphere_session, text, fragment);
}

}  // namespace

TEST_CASE("sphere session json: minimal file", "[calibration]") {
  const SphereSession s = parse_sphere_session(kMinimal, "s.json");
  CHECK(s.sphere_radius_mm == 12.7);
  REQUIRE(s.profiles.size() == 1);
  CHECK(s.profiles[0].p_sensor_mm.size() == 2);
  CHECK(s.profiles[0].p_sensor_mm[1].z() == 228.2);
  CHECK(s.profiles[0].p_sensor_mm[1].y() == 0);
  CHECK(s.profiles[0].T_base_flange.translation().z() == Approx(450));
  CHECK(s.station_of_profile[0] == 3);
  CHECK_FALSE(s.nominal_T_flange_sensor.has_value());
}

TEST_CASE("sphere session json: simulated session round trip", "[calibration]") {
  SphereSessionPlan plan;
  plan.azimuths = 3;
  const KukaFrame truth = offset_mount({0, 0, 60, 90, 0, 0}, 1.5, 0.8, 1);
  const auto sim = simulate_sphere_session(scancontrol_29xx_100_spec(), truth, SphereTarget{}, plan, 1);
  SphereSession s;
  s.sphere_radius_mm = 12.7;
  s.nominal_T_flange_sensor = KukaFrame{0, 0, 60, 90, 0, 0};
  s.true_T_flange_sensor = truth;
  s.profiles = sim.profiles;
  s.station_of_profile = sim.station_of_profile;
  const SphereSession back = parse_sphere_session(format_sphere_session(s), "mem");
  REQUIRE(back.profiles.size() == s.profiles.size());
  for (std::size_t i = 0; i < s.profiles.size(); ++i) {
    CHECK(back.profiles[i].p_sensor_mm == s.profiles[i].p_sensor_mm);
    CHECK(translation_distance_mm(back.profiles[i].T_base_flange, s.profiles[i].T_base_flange) < 1e-9);
    CHECK(rotation_distance_deg(back.profiles[i].T_base_flange, s.profiles[i].T_base_flange) < 1e-9);
    CHECK(back.station_of_profile[i] == s.station_of_profile[i]);
  }
  REQUIRE(back.true_T_flange_sensor.has_value());
  CHECK(back.true_T_flange_sensor->c_deg == truth.c_deg);
  CHECK(back.nominal_T_flange_sensor->a_deg == 90);
}

TEST_CASE("sphere session json: bad input is a clear error", "[calibration]") {
  const std::string ok = kMinimal;
  require_error("", "not valid JSON");
  require_error("{\"format\": ", "not valid JSON");
  require_error("[1, 2]", "top level: expected an object");
  require_error(replace(ok, "pelletcell-sphere-calibration", "other"), "format: expected");
  require_error(replace(ok, "\"version\": 1", "\"version\": 2"), "version: expected 1");
  require_error(replace(ok, "\"sphere_radius_mm\": 12.7,", ""), "missing key \"sphere_radius_mm\"");
  require_error(replace(ok, "12.7", "-3"), "sphere_radius_mm: must be > 0");
  require_error(replace(ok, "12.7", "\"big\""), "sphere_radius_mm: expected a number, got string");
  require_error(replace(ok, "[-0.5, 228.2]", "[-0.5, 228.2, 1]"),
                "profiles[0].points_xz_mm[1]: expected [x, z] as two numbers");
  require_error(replace(ok, "[-0.5, 228.2]", "[-0.5, null]"),
                "profiles[0].points_xz_mm[1]: expected a number, got null");
  require_error(replace(ok, ", \"c\": 180", ""), "profiles[0].T_base_flange: missing key \"c\"");
  require_error(replace(ok, "\"c\": 180", "\"c\": 180, \"d\": 1"), "unknown key \"d\"");
  require_error(replace(ok, "\"station\": 3", "\"station\": -1"), "profiles[0].station");
  require_error(replace(ok, "\"station\": 3", "\"stations\": 3"), "profiles[0]: unknown key \"stations\"");
  require_error(R"({"format": "pelletcell-sphere-calibration", "version": 1, "sphere_radius_mm": 1,
                   "profiles": 3})", "profiles: expected an array");
  require_error(replace(ok, "\"version\": 1,", "\"version\": 1, \"extra\": 0,"), "unknown key \"extra\"");
}
