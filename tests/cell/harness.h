#pragma once
// Runs a CellController against the world fake on the test's thread: commands are queued before
// run() and from the observer (which sees every event as the controller emits it).
#include <functional>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "core/cell/cell_controller.h"

namespace pelletcell::cell::testing {

struct Recorder : CellObserver {
  std::vector<nlohmann::json> events;
  int scans_seen = 0;
  CellController* controller = nullptr;
  // Final states: when one is entered the run is shut down (unless on_event handled it).
  std::set<std::string> stop_at{"bin_empty", "nothing_pickable", "faulted", "tubes_full"};
  std::function<bool(const nlohmann::json&)> on_event_hook;  // true: handled, do not stop
  std::function<void(int, const std::vector<Detection>&, const PickPlan&)> on_scan_hook;
  std::string last_state = "idle";

  void on_event(const CellEvent& e) override {
    events.push_back(nlohmann::json::parse(e.json));
    const nlohmann::json& j = events.back();
    if (on_event_hook && on_event_hook(j)) return;
    if (j["kind"] == "state") {
      last_state = j["to"];
      if (stop_at.count(last_state) && controller) controller->command("shutdown");
    }
  }
  void on_scan(int index, const ScanData&, const std::vector<Detection>& detections, const PickPlan& plan) override {
    ++scans_seen;
    if (on_scan_hook) on_scan_hook(index, detections, plan);
  }

  std::vector<nlohmann::json> of_kind(const std::string& kind) const {
    std::vector<nlohmann::json> out;
    for (const auto& j : events)
      if (j["kind"] == kind) out.push_back(j);
    return out;
  }
  bool entered(const std::string& state) const {
    for (const auto& j : events)
      if (j["kind"] == "state" && j["to"] == state) return true;
    return false;
  }
};

}  // namespace pelletcell::cell::testing
