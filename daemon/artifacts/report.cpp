#include "daemon/artifacts/report.h"

#include <cmath>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <numeric>
#include <sstream>
#include <vector>

#include "core/common/error.h"

namespace pelletcell::artifacts {
namespace {

using nlohmann::json;

const json& field(const json& object, const char* key, const std::string& source) {
  if (!object.is_object()) throw FileFormatError(source + ": expected a JSON object");
  const auto it = object.find(key);
  if (it == object.end()) throw FileFormatError(source + ": missing \"" + key + "\"");
  return *it;
}

int count_field(const json& object, const char* key, const std::string& source) {
  const json& value = field(object, key, source);
  if (!value.is_number_integer() || value.get<long long>() < 0) {
    throw FileFormatError(source + ": \"" + key + "\" must be a non-negative integer");
  }
  return value.get<int>();
}

double number_field(const json& object, const char* key, const std::string& source) {
  const json& value = field(object, key, source);
  if (!value.is_number() || !std::isfinite(value.get<double>())) {
    throw FileFormatError(source + ": \"" + key + "\" must be a number");
  }
  return value.get<double>();
}

// The daemon may report its counters flat or as the CellCounters object under "counters".
const json& counters_of(const json& stats) {
  if (!stats.is_object()) throw FileFormatError("daemon stats: expected a JSON object");
  const auto it = stats.find("counters");
  return it != stats.end() && it->is_object() ? *it : stats;
}

std::vector<int> daemon_tube_fill(const json& stats) {
  const char* key = stats.contains("tube_fill") ? "tube_fill" : "tubes";
  const json& tubes = field(stats, key, "daemon stats");
  if (!tubes.is_array()) throw FileFormatError(std::string("daemon stats: \"") + key + "\" must be a list");
  std::vector<int> fill;
  for (const json& t : tubes) {
    if (!t.is_number_integer() || t.get<long long>() < 0) {
      throw FileFormatError(std::string("daemon stats: \"") + key + "\" must hold non-negative integers");
    }
    fill.push_back(t.get<int>());
  }
  return fill;
}

std::vector<int> truth_tube_fill(const json& truth) {
  const json& tubes = field(truth, "tubes", "truth");
  if (!tubes.is_array()) throw FileFormatError("truth: \"tubes\" must be a list of id lists");
  std::vector<int> fill;
  for (const json& t : tubes) {
    if (!t.is_array()) throw FileFormatError("truth: \"tubes\" must be a list of id lists");
    fill.push_back(static_cast<int>(t.size()));
  }
  return fill;
}

double ratio(double numerator, double denominator) { return denominator > 0 ? numerator / denominator : 0.0; }

// The daemon's own figure (its clock, first activity to last insert) when it gives one; else the
// demo's wall time from start to the end of the run per inserted pellet.
double mean_cycle_s(const json& stats, double run_seconds, int inserted) {
  const auto it = stats.find("mean_cycle_s");
  if (it != stats.end() && it->is_number() && it->get<double>() > 0 && std::isfinite(it->get<double>())) {
    return it->get<double>();
  }
  return ratio(std::max(0.0, run_seconds), inserted);
}

std::string list_text(const std::vector<int>& values) {
  std::string text = "[";
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (i > 0) text += ',';
    text += std::to_string(values[i]);
  }
  text += ']';
  return text;
}

}  // namespace

json build_report(const json& stats, const json& truth, double run_seconds) {
  const json& counters = counters_of(stats);
  const std::string cs = "daemon stats";
  const int scans = count_field(counters, "scans", cs);
  const int attempted = count_field(counters, "picks_attempted", cs);
  const int failed = count_field(counters, "failed_picks", cs);
  const int inserted = count_field(counters, "inserted", cs);
  const int picks_ok = counters.contains("picks_ok") ? count_field(counters, "picks_ok", cs)
                                                     : std::max(0, attempted - failed);
  const double compute_ms_total = number_field(counters, "compute_ms_total", cs);
  const std::vector<int> tubes = daemon_tube_fill(stats);

  const int pellets = count_field(truth, "pellets_initial", "truth");
  const int truth_inserted = count_field(field(truth, "events", "truth"), "inserted", "truth events");
  const std::vector<int> truth_tubes = truth_tube_fill(truth);

  std::vector<std::string> errors;
  if (truth_inserted != inserted) {
    errors.push_back("inserted: daemon counts " + std::to_string(inserted) + ", the simulator " +
                     std::to_string(truth_inserted));
  }
  if (tubes != truth_tubes) {
    errors.push_back("tube fill: daemon " + list_text(tubes) + ", simulator " + list_text(truth_tubes));
  }
  const int in_tubes = std::accumulate(tubes.begin(), tubes.end(), 0);
  if (in_tubes != inserted) {
    errors.push_back("daemon: " + std::to_string(inserted) + " inserted but its tubes hold " +
                     std::to_string(in_tubes));
  }

  json report = {
      {"pellets_in_bin", pellets},
      {"inserted", inserted},
      {"picks_attempted", attempted},
      {"failed_picks", failed},
      {"scans", scans},
      {"picks_per_scan", ratio(picks_ok, scans)},
      {"pick_success_rate", ratio(picks_ok, attempted)},
      {"mean_cycle_s", mean_cycle_s(stats, run_seconds, inserted)},
      {"compute_ms_per_pick", ratio(compute_ms_total, attempted)},
      {"tubes", tubes},
  };
  // Released over a tube whose mouth beam saw no pass (the tube was marked jammed); like errors,
  // only there when it happened, so a clean run has exactly the keys.
  const int lost_at_tube = counters.contains("lost_at_tube") ? count_field(counters, "lost_at_tube", cs) : 0;
  if (lost_at_tube > 0) report["lost_at_tube"] = lost_at_tube;
  if (!errors.empty()) report["errors"] = errors;
  return report;
}

bool report_complete(const json& report) {
  return !report.contains("errors") && report.at("pellets_in_bin").get<int>() > 0 &&
         report.at("inserted").get<int>() == report.at("pellets_in_bin").get<int>();
}

std::string format_report(const json& report) {
  std::ostringstream out;
  out << std::fixed;
  const auto count = [&](const char* key) { return report.at(key).get<int>(); };
  const auto number = [&](const char* key) { return report.at(key).get<double>(); };
  out << "pellets in bin      " << count("pellets_in_bin") << "\n"
      << "inserted            " << count("inserted") << "\n"
      << "picks attempted     " << count("picks_attempted") << " (" << count("failed_picks")
      << " failed)\n"
      << "scans               " << count("scans") << "\n"
      << std::setprecision(1) << "picks per scan      " << number("picks_per_scan") << "\n"
      << std::setprecision(1) << "pick success        " << 100.0 * number("pick_success_rate") << " %\n"
      << std::setprecision(2) << "mean cycle          " << number("mean_cycle_s") << " s per pellet\n"
      << std::setprecision(1) << "compute per pick    " << number("compute_ms_per_pick") << " ms\n"
      << "tubes               " << list_text(report.at("tubes").get<std::vector<int>>()) << "\n";
  if (report.value("lost_at_tube", 0) > 0) out << "lost at a tube      " << count("lost_at_tube") << " (tube marked jammed)\n";
  if (report.contains("errors")) {
    for (const auto& e : report.at("errors")) out << "ERROR               " << e.get<std::string>() << "\n";
  }
  out << (report_complete(report) ? "bin emptied: every pellet inserted\n"
                                  : "NOT complete: " + std::to_string(count("pellets_in_bin") - count("inserted")) +
                                        " pellet(s) not inserted or counts disagree\n");
  return out.str();
}

}  // namespace pelletcell::artifacts
