#include "daemon/operator/cell_events.h"

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

namespace pelletcell::daemon {

CellEvents::CellEvents(Publish publish, const Notifier& notifier, cell::CellObserver* artifacts)
    : publish_(std::move(publish)), notifier_(notifier), artifacts_(artifacts) {}

void CellEvents::on_event(const cell::CellEvent& event) {
  nlohmann::json j = nlohmann::json::parse(event.json, nullptr, false);
  if (j.is_discarded() || !j.is_object()) j = nlohmann::json::object();
  if (event.kind == "state") {
    const std::string from = j.value("from", "?"), to = j.value("to", "?"), cause = j.value("cause", "");
    spdlog::info("state {} -> {}: {}", from, to, cause);
    notifier_.send(status_message(to + ": " + cause));
    const std::lock_guard lock(mutex_);
    if (figures_.first_active_ns == 0 && from == "idle") figures_.first_active_ns = event.t_ns;
    figures_.last_state = to;
  } else if (event.kind == "fault") {
    spdlog::error("fault: {}", j.value("cause", event.json));
  } else if (event.kind == "pick" && !j.value("ok", true)) {
    spdlog::warn("pick failed: {}", event.json);
  } else if (event.kind == "drop") {
    spdlog::warn("part dropped: {}", event.json);
  } else {
    spdlog::info("{}: {}", event.kind, event.json);
  }
  if (event.kind == "insert") {
    const std::lock_guard lock(mutex_);
    figures_.last_insert_ns = event.t_ns;
    ++figures_.inserts;
  }
  if (publish_) publish_(event.json);
  if (artifacts_ != nullptr) {
    try {
      artifacts_->on_event(event);
    } catch (const std::exception& e) {
      spdlog::error("run artifacts: {}", e.what());
    }
  }
}

void CellEvents::on_scan(int scan_index, const cell::ScanData& scan, const std::vector<Detection>& detections,
                         const PickPlan& plan) {
  if (artifacts_ == nullptr) return;
  try {
    artifacts_->on_scan(scan_index, scan, detections, plan);
  } catch (const std::exception& e) {
    spdlog::error("run artifacts, scan {}: {}", scan_index, e.what());
  }
}

RunFigures CellEvents::figures() const {
  const std::lock_guard lock(mutex_);
  return figures_;
}

}  // namespace pelletcell::daemon
