// The hot-cell rule for the empty-bin inference (picking.infer_empty): over the demo's piles,
// seeds 1-8 with 10 and 30 pellets, no run may end bin_empty with a pellet left in the world,
// and a run that ends by inference ends only once the world is empty. CELL_BINS_SEEDS="a b"
// narrows the seeds (same pile generator as test_bins.cpp).
#include <catch2/catch.hpp>
#include <cstdlib>
#include <iostream>
#include <sstream>

#include "bin_run.h"

using namespace pelletcell;
using namespace pelletcell::cell;
using namespace pelletcell::cell::testing;

namespace {

std::vector<std::uint64_t> seeds() {
  std::vector<std::uint64_t> out;
  if (const char* env = std::getenv("CELL_BINS_SEEDS")) {
    std::istringstream in(env);
    for (std::uint64_t s; in >> s;) out.push_back(s);
  }
  if (out.empty()) out = {1, 2, 3, 4, 5, 6, 7, 8};
  return out;
}

// The state the run ended in (before the harness's shutdown) and its cause.
std::pair<std::string, std::string> end_of(const Recorder& recorder) {
  std::pair<std::string, std::string> out;
  for (const auto& j : recorder.events)
    if (j["kind"] == "state" && recorder.stop_at.count(j["to"].get<std::string>())) out = {j["to"], j["cause"]};
  return out;
}

}  // namespace

TEST_CASE("no demo bin ends bin_empty with a pellet left in the world", "[cell][bins][empty_proof]") {
  const CellConfig config = sim_cell_config();
  REQUIRE(config.picking.infer_empty);
  int inferred = 0;
  for (int pellets : {10, 30}) {
    for (std::uint64_t seed : seeds()) {
      BinRun run(config, pellets, static_cast<std::uint64_t>(seed));
      run.run();
      WorldCellDevices& devices = run.devices;
      const Recorder& recorder = run.recorder;
      CellController& controller = run.controller;
      const CellStatus status = controller.status();
      const int left = static_cast<int>(devices.world().pile().pellets.size());
      const auto [end, cause] = end_of(recorder);
      const bool by_inference = end == "bin_empty" && cause.rfind("inferred from scan", 0) == 0;
      INFO(pellets << " pellets, seed " << seed << ": " << end << " (" << cause << "); left " << left);
      CHECK(recorder.entered("bin_empty") == (left == 0));
      if (recorder.entered("bin_empty")) CHECK(left == 0);
      if (by_inference) {
        ++inferred;
        CHECK(left == 0);
        CHECK_FALSE(devices.world().held_pellet().has_value());
      }
      std::cerr << pellets << " pellets seed " << seed << ": " << (left == 0 ? "empty" : "left " + std::to_string(left))
                << ", scans " << status.counters.scans << (by_inference ? ", inferred" : "") << "\n";
    }
  }
  WARN(inferred << " runs ended by inference");
}

// Figures, not a test: CELL_BINS_SEEDS as above, CELL_INFER_EMPTY=0 turns the inference off, so
// the same binary measures both (docs/BENCHMARKS.md, "Simulated cell").
TEST_CASE("measure scans per bin with and without the inference", "[.measure_empty]") {
  CellConfig config = sim_cell_config();
  if (const char* env = std::getenv("CELL_INFER_EMPTY")) config.picking.infer_empty = std::string(env) != "0";
  int all_picks = 0, all_scans = 0;
  for (int pellets : {10, 30}) {
    for (std::uint64_t seed : seeds()) {
      BinRun run(config, pellets, static_cast<std::uint64_t>(seed));
      run.run();
      WorldCellDevices& devices = run.devices;
      const Recorder& recorder = run.recorder;
      CellController& controller = run.controller;
      const CellStatus s = controller.status();
      std::string batches;
      for (const auto& scan : recorder.of_kind("scan")) batches += std::to_string(scan["batch"].size()) + " ";
      all_picks += s.counters.picks_attempted;
      all_scans += s.counters.scans;
      std::cout << "infer_empty " << config.picking.infer_empty << " pellets " << pellets << " seed " << seed
                << ": inserted " << s.counters.inserted << " left " << devices.world().pile().pellets.size()
                << " scans " << s.counters.scans << " picks " << s.counters.picks_attempted << " picks/scan "
                << (s.counters.scans ? static_cast<double>(s.counters.picks_attempted) / s.counters.scans : 0)
                << " batches " << batches << "| " << end_of(recorder).first << ": " << end_of(recorder).second.substr(0, 50)
                << "\n";
    }
  }
  std::cout << "total picks " << all_picks << " scans " << all_scans << "\n";
}
