// The camera in `status`: the devices JSON gains a "camera" object with the link's state and
// cause, for real and fake devices alike, and pelletctl's status printer gives it one line.
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "daemon/operator/devices_json.h"
#include "tools/pelletctl/operator_format.h"

using namespace pelletcell;
using nlohmann::json;

namespace {
devices::CameraLinkStatus reconnecting_camera() {
  devices::CameraLinkStatus s;
  s.state = devices::CameraLinkState::reconnecting;
  s.device = "camera 127.0.0.1:32002";
  s.frames = 12;
  s.failures = 3;
  s.last_error = "camera 127.0.0.1:32002: connect(): Connection refused";
  s.width = 1280;
  s.height = 1024;
  s.counter = 40;
  s.latest_age_ms = 1500.0;
  return s;
}
}  // namespace

TEST_CASE("devices JSON: camera added beside the other devices, their keys kept") {
  const json j = json::parse(daemon::with_camera_json(R"({"kind":"fake","moves":3,"scans":1})", reconnecting_camera()));
  CHECK(j.at("kind") == "fake");
  CHECK(j.at("moves") == 3);
  const json& camera = j.at("camera");
  CHECK(camera.at("state") == "reconnecting");
  CHECK(camera.at("device") == "camera 127.0.0.1:32002");
  CHECK(camera.at("frames") == 12);
  CHECK(camera.at("failures") == 3);
  CHECK(camera.at("width") == 1280);
  CHECK(camera.at("height") == 1024);
  CHECK(camera.at("counter") == 40);
  CHECK(camera.at("latest_age_ms") == 1500.0);
  CHECK_THAT(camera.at("last_error").get<std::string>(), Catch::Contains("Connection refused"));
}

TEST_CASE("devices JSON: a disabled camera, no frame yet: age null; text that is not an object kept") {
  const json j = json::parse(daemon::camera_status_json(devices::CameraLinkStatus{}));
  CHECK(j.at("state") == "disabled");
  CHECK(j.at("latest_age_ms").is_null());
  const json wrapped = json::parse(daemon::with_camera_json("not json", devices::CameraLinkStatus{}));
  CHECK(wrapped.at("devices") == "not json");
  CHECK(wrapped.at("camera").at("state") == "disabled");
}

TEST_CASE("pelletctl status: one camera line with state, device, size and the cause while down") {
  json status{{"state", "scanning"}, {"devices", json::parse(daemon::with_camera_json("{}", reconnecting_camera()))}};
  const std::string text = cli::format_result("status", status.dump());
  CHECK_THAT(text, Catch::Contains("camera     reconnecting, camera 127.0.0.1:32002, 1280x1024, 12 frames: camera "
                                   "127.0.0.1:32002: connect(): Connection refused\n"));

  devices::CameraLinkStatus up = reconnecting_camera();
  up.state = devices::CameraLinkState::connected;
  status["devices"] = json::parse(daemon::with_camera_json("{}", up));
  const std::string connected = cli::format_result("status", status.dump());
  // An old cause is not news once connected: the line ends after the frames.
  CHECK_THAT(connected, Catch::Contains("camera     connected, camera 127.0.0.1:32002, 1280x1024, 12 frames\n"));

  status["devices"] = json{{"kind", "fake"}};
  CHECK_THAT(cli::format_result("status", status.dump()), !Catch::Contains("camera     "));
}
