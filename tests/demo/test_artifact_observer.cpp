// RunArtifacts as the controller sees it: events become lines at once, scans become files.
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/detection/common/synthetic_pile.h"
#include "daemon/artifacts/artifact_observer.h"

using namespace pelletcell;

TEST_CASE("event line: seq and t_ns first, the event's own fields kept, unreadable JSON kept as text") {
  const cell::CellEvent state{12, 3400, "state", R"({"kind":"state","from":"idle","to":"homing","cause":"start"})"};
  const auto line = nlohmann::json::parse(artifacts::event_line(state));
  CHECK(line.at("seq") == 12);
  CHECK(line.at("t_ns") == 3400);
  CHECK(line.at("to") == "homing");
  CHECK(artifacts::event_line(state).rfind("{\"seq\":12,\"t_ns\":3400,\"kind\":\"state\"", 0) == 0);
  const cell::CellEvent broken{13, 3500, "pick", "{not json"};
  CHECK(nlohmann::json::parse(artifacts::event_line(broken)).at("raw") == "{not json");
}

TEST_CASE("run artifacts: events.jsonl while running, scan files after flush") {
  const auto dir = std::filesystem::temp_directory_path() / ("pelletcell_run_" + std::to_string(::getpid())) / "run";
  BinSpec bin;
  bin.x_min_mm = 440, bin.x_max_mm = 560, bin.y_min_mm = -40, bin.y_max_mm = 40;
  bin.floor_z_mm = 100, bin.wall_height_mm = 60;
  {
    artifacts::RunArtifacts run(dir.string(), bin);
    run.on_event({1, 10, "state", R"({"kind":"state","to":"scanning"})"});
    std::ifstream early(dir / "events.jsonl");
    std::string first;
    REQUIRE(std::getline(early, first));
    CHECK(nlohmann::json::parse(first).at("to") == "scanning");

    SyntheticPileParams params;
    params.bin = bin;
    params.pellets = 4;
    params.spacing_mm = 0.3;
    const auto pile = make_synthetic_pile(params);
    std::vector<Detection> detections;
    for (const auto& c : pile.pellets) detections.push_back({c, PelletClass::tilted, 0, 10, 1});
    PickPlan plan;
    plan.picks.resize(detections.size());
    for (int i = 0; i < static_cast<int>(detections.size()); ++i) plan.order.push_back(i);
    run.on_scan(1, {pile.cloud, {}, {}}, detections, plan);
    run.on_scan(2, {pile.cloud, {}, {}}, detections, plan);
    run.flush();
    CHECK(run.scans_written() == 2);
    CHECK(std::filesystem::file_size(dir / "scan_001.png") > 1000);
    CHECK(std::filesystem::exists(dir / "scan_002.ply"));
    run.on_scan(3, {pile.cloud, {}, {}}, detections, plan);
  }  // the destructor writes what is still queued
  CHECK(std::filesystem::exists(dir / "scan_003.png"));
  std::filesystem::remove_all(dir.parent_path());
}
