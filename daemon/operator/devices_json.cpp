#include "daemon/operator/devices_json.h"

#include <nlohmann/json.hpp>

namespace pelletcell::daemon {
namespace {

nlohmann::json frame_json(const KukaFrame& f) {
  return {{"x", f.x_mm}, {"y", f.y_mm}, {"z", f.z_mm}, {"a", f.a_deg}, {"b", f.b_deg}, {"c", f.c_deg}};
}

nlohmann::json camera_json(const devices::CameraLinkStatus& s) {
  nlohmann::json j{{"state", devices::to_string(s.state)},
                   {"device", s.device},
                   {"frames", s.frames},
                   {"failures", s.failures},
                   {"last_error", s.last_error},
                   {"width", s.width},
                   {"height", s.height},
                   {"counter", s.counter}};
  j["latest_age_ms"] = s.latest_age_ms ? nlohmann::json(*s.latest_age_ms) : nlohmann::json(nullptr);
  return j;
}

}  // namespace

std::string devices_status_json(const devices::DevicesStatus& s) {
  const auto& rsi = s.rsi.driver;
  nlohmann::json j{
      {"state", devices::to_string(s.state)},
      {"rsi", {{"state", rsi::to_string(rsi.state)},
               {"fault", rsi::to_string(rsi.fault)},
               {"fault_message", rsi.fault_message},
               {"moving", s.rsi.moving},
               {"session_note", s.rsi.session_note},  // what a move waits for, or why a session is refused
               {"realtime_scheduling", rsi.realtime_scheduling},
               {"memory_locked", rsi.memory_locked},
               // robot.rsi_cpu / rsi_standby_cpu as asked and whether the affinity took
               {"cpu", rsi.cpu},
               {"pinned", rsi.pinned},
               {"standby_running", rsi.standby_running},
               {"standby_cpu", rsi.standby_cpu},
               {"standby_pinned", rsi.standby_pinned},
               {"standby_realtime", rsi.standby_realtime},
               {"late_replies", rsi.counters.late_replies},
               {"standby_replies", rsi.counters.standby_replies}}},
      {"gripper", {{"state", gripper::to_string(s.gripper.state)},
                   {"connected", s.gripper.connected},
                   {"vacuum_ok", s.gripper.vacuum_ok},
                   {"part_present", s.gripper.part_present},
                   {"vacuum_mbar", s.gripper.vacuum_mbar}}},
      {"scanner", {{"state", scanner::to_string(s.scanner.state)},
                   {"profiles", s.scanner.profiles},
                   {"lost", s.scanner.lost},
                   {"frames_bad", s.scanner.frames_bad},
                   {"last_error", s.scanner.last_error}}},
      {"scans", s.scans}};
  if (s.tcp_pose) j["tcp_pose"] = frame_json(*s.tcp_pose);
  return j.dump();
}

std::string camera_status_json(const devices::CameraLinkStatus& status) { return camera_json(status).dump(); }

std::string with_camera_json(const std::string& devices_json, const devices::CameraLinkStatus& camera) {
  nlohmann::json j = nlohmann::json::parse(devices_json, nullptr, false);
  if (!j.is_object()) j = nlohmann::json{{"devices", devices_json}};
  j["camera"] = camera_json(camera);
  return j.dump();
}

}  // namespace pelletcell::daemon
