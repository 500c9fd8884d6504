// build_report against hand-computed figures: the definitions of docs/demo.md.
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>
#include <set>

#include "core/common/error.h"
#include "daemon/artifacts/report.h"

using nlohmann::json;
using pelletcell::artifacts::build_report;
using pelletcell::artifacts::report_complete;

namespace {

json ten_pellet_stats() {
  return {{"scans", 2},        {"picks_attempted", 11}, {"picks_ok", 10},
          {"failed_picks", 1}, {"inserted", 10},        {"dropped", 0},
          {"compute_ms_total", 84.0}, {"tube_fill", {6, 4, 0}}};
}

json ten_pellet_truth() {
  return {{"pellets_initial", 10}, {"in_bin", 0}, {"held", nullptr},
          {"tubes", {{0, 1, 2, 3, 4, 5}, {6, 7, 8, 9}, json::array()}},
          {"jammed", json::array()}, {"lost", json::array()},
          {"events", {{"inserted", 10}, {"sealed", 11}}}};
}

}  // namespace

TEST_CASE("report: figures of a complete run") {
  const json report = build_report(ten_pellet_stats(), ten_pellet_truth(), 50.0);
  CHECK(report.at("pellets_in_bin") == 10);
  CHECK(report.at("inserted") == 10);
  CHECK(report.at("picks_attempted") == 11);
  CHECK(report.at("failed_picks") == 1);
  CHECK(report.at("scans") == 2);
  CHECK(report.at("picks_per_scan").get<double>() == Approx(5.0));
  CHECK(report.at("pick_success_rate").get<double>() == Approx(10.0 / 11.0));
  CHECK(report.at("mean_cycle_s").get<double>() == Approx(5.0));
  CHECK(report.at("compute_ms_per_pick").get<double>() == Approx(84.0 / 11.0));  // per attempt
  CHECK(report.at("tubes") == json({6, 4, 0}));
  CHECK(report_complete(report));
}

TEST_CASE("report: the daemon's own mean cycle wins over the demo's wall time") {
  json stats = ten_pellet_stats();
  stats["mean_cycle_s"] = 4.25;
  CHECK(build_report(stats, ten_pellet_truth(), 50.0).at("mean_cycle_s").get<double>() == Approx(4.25));
  stats["mean_cycle_s"] = 0.0;  // no insert timed by the daemon: the wall time per insert
  CHECK(build_report(stats, ten_pellet_truth(), 50.0).at("mean_cycle_s").get<double>() == Approx(5.0));
}

TEST_CASE("report: exactly the issue's keys") {
  const json report = build_report(ten_pellet_stats(), ten_pellet_truth(), 50.0);
  std::set<std::string> keys;
  for (const auto& item : report.items()) keys.insert(item.key());
  CHECK(keys == std::set<std::string>{"pellets_in_bin", "inserted", "picks_attempted", "failed_picks", "scans",
                                      "picks_per_scan", "pick_success_rate", "mean_cycle_s",
                                      "compute_ms_per_pick", "tubes"});
}

TEST_CASE("report: counters nested under counters, tube fill as tubes, picks_ok derived") {
  json stats = {{"counters", ten_pellet_stats()}, {"tubes", {6, 4, 0}}};
  stats["counters"].erase("tube_fill");
  stats["counters"].erase("picks_ok");
  const json report = build_report(stats, ten_pellet_truth(), 50.0);
  CHECK(report.at("pick_success_rate").get<double>() == Approx(10.0 / 11.0));
  CHECK(report.at("tubes") == json({6, 4, 0}));
  CHECK(report_complete(report));
}

TEST_CASE("report: the daemon and the simulator disagree on inserted") {
  json truth = ten_pellet_truth();
  truth["events"]["inserted"] = 9;
  truth["tubes"][1] = {6, 7, 8};
  const json report = build_report(ten_pellet_stats(), truth, 50.0);
  REQUIRE(report.contains("errors"));
  CHECK(report.at("errors").size() == 2);  // the count and the tube fill
  CHECK_FALSE(report_complete(report));
}

TEST_CASE("report: daemon tubes that do not add up to its inserted count") {
  json stats = ten_pellet_stats();
  stats["tube_fill"] = {6, 3, 0};
  json truth = ten_pellet_truth();
  truth["tubes"][1] = {6, 7, 8};
  const json report = build_report(stats, truth, 50.0);
  REQUIRE(report.contains("errors"));
  CHECK(report.at("errors").size() == 1);
  CHECK_FALSE(report_complete(report));
}

TEST_CASE("report: a bin not emptied is incomplete without being an error") {
  json stats = ten_pellet_stats();
  stats["inserted"] = 7;
  stats["picks_ok"] = 7;
  stats["tube_fill"] = {6, 1, 0};
  json truth = ten_pellet_truth();
  truth["events"]["inserted"] = 7;
  truth["in_bin"] = 3;
  truth["tubes"][1] = {6};
  const json report = build_report(stats, truth, 70.0);
  CHECK_FALSE(report.contains("errors"));
  CHECK(report.at("mean_cycle_s").get<double>() == Approx(10.0));
  CHECK_FALSE(report_complete(report));
}

TEST_CASE("report: a run that never scanned divides by nothing") {
  const json stats = {{"scans", 0}, {"picks_attempted", 0}, {"picks_ok", 0}, {"failed_picks", 0},
                      {"inserted", 0}, {"compute_ms_total", 0.0}, {"tube_fill", {0, 0}}};
  const json truth = {{"pellets_initial", 5}, {"tubes", {json::array(), json::array()}}, {"events", {{"inserted", 0}}}};
  const json report = build_report(stats, truth, 3.0);
  CHECK(report.at("picks_per_scan") == 0.0);
  CHECK(report.at("pick_success_rate") == 0.0);
  CHECK(report.at("mean_cycle_s") == 0.0);
  CHECK(report.at("compute_ms_per_pick") == 0.0);
  CHECK_FALSE(report_complete(report));
}

TEST_CASE("report: malformed inputs are named errors") {
  using pelletcell::FileFormatError;
  json no_scans = ten_pellet_stats();
  no_scans.erase("scans");
  CHECK_THROWS_WITH(build_report(no_scans, ten_pellet_truth(), 1.0), Catch::Contains("\"scans\""));
  json negative = ten_pellet_stats();
  negative["inserted"] = -1;
  CHECK_THROWS_AS(build_report(negative, ten_pellet_truth(), 1.0), FileFormatError);
  json text_tubes = ten_pellet_truth();
  text_tubes["tubes"] = "full";
  CHECK_THROWS_WITH(build_report(ten_pellet_stats(), text_tubes, 1.0), Catch::Contains("truth"));
  CHECK_THROWS_AS(build_report(json::array(), ten_pellet_truth(), 1.0), FileFormatError);
  CHECK_THROWS_AS(build_report(ten_pellet_stats(), json("x"), 1.0), FileFormatError);
  json no_events = ten_pellet_truth();
  no_events.erase("events");
  CHECK_THROWS_AS(build_report(ten_pellet_stats(), no_events, 1.0), FileFormatError);
}
