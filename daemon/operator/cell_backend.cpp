#include "daemon/operator/cell_backend.h"

#include <nlohmann/json.hpp>

#include "daemon/logging/logging.h"

namespace pelletcell::daemon {
namespace {

using nlohmann::json;

json counters_json(const cell::CellCounters& c) {
  return {{"scans", c.scans},           {"picks_attempted", c.picks_attempted},
          {"picks_ok", c.picks_ok},     {"failed_picks", c.failed_picks},
          {"inserted", c.inserted},     {"dropped", c.dropped},
          {"lost_at_tube", c.lost_at_tube}, {"compute_ms_total", c.compute_ms_total}};
}

double ratio(double numerator, double denominator) { return denominator > 0 ? numerator / denominator : 0.0; }

}  // namespace

CellBackend::CellBackend(cell::CellController& controller, const CellEvents& events,
                         std::function<std::int64_t()> now_ns, std::function<std::string()> devices_json)
    : controller_(controller), events_(events), now_ns_(std::move(now_ns)), devices_json_(std::move(devices_json)) {}

std::string CellBackend::command(std::string_view name) { return controller_.command(name); }

std::string CellBackend::status_json() {
  const cell::CellStatus s = controller_.status();
  json j{{"state", cell::to_string(s.state)},
         {"cause", s.cause},
         {"since_s", s.since_ns > 0 ? static_cast<double>(now_ns_() - s.since_ns) * 1e-9 : 0.0},
         {"fault", s.fault},
         {"batch_left", s.batch_left},
         {"held_detection", s.held_detection ? json(*s.held_detection) : json(nullptr)},
         {"counters", counters_json(s.counters)},
         {"tube_fill", s.tube_fill},
         {"log_level", log_level()}};
  if (devices_json_) {
    const json devices = json::parse(devices_json_(), nullptr, false);
    if (!devices.is_discarded()) j["devices"] = devices;
  }
  return j.dump();
}

std::string CellBackend::stats_json() {
  const cell::CellStatus s = controller_.status();
  const RunFigures f = events_.figures();
  const cell::CellCounters& c = s.counters;
  json j = counters_json(c);
  j["state"] = cell::to_string(s.state);
  j["tubes"] = s.tube_fill;
  j["picks_per_scan"] = ratio(c.picks_ok, c.scans);
  j["pick_success_rate"] = ratio(c.picks_ok, c.picks_attempted);
  j["compute_ms_per_pick"] = ratio(c.compute_ms_total, c.picks_attempted);
  // From the first activity to the last insert, per insert of this run (not of the journal).
  j["mean_cycle_s"] = f.inserts > 0 && f.first_active_ns > 0
                          ? static_cast<double>(f.last_insert_ns - f.first_active_ns) * 1e-9 / f.inserts
                          : 0.0;
  j["inserts_this_run"] = f.inserts;
  return j.dump();
}

std::string CellBackend::tubes_json() {
  json tubes = json::array();
  int fill = 0, capacity = 0;
  for (const auto& t : controller_.tubes()) {
    tubes.push_back({{"fill", t.fill}, {"capacity", t.capacity}, {"mark", cell::to_string(t.mark)}});
    fill += t.fill;
    capacity += t.capacity;
  }
  return json{{"tubes", tubes}, {"fill_total", fill}, {"capacity_total", capacity}}.dump();
}

std::string CellBackend::set_log_level(std::string_view level) { return daemon::set_log_level(level); }

}  // namespace pelletcell::daemon
