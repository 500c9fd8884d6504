#pragma once
// One demo bin run by the controller against the simulated world in virtual time, shared by the
// bin suites (test_bins.cpp, test_bins_empty.cpp): the pile pelletcell-sim generates for
// (pellets, seed) with its defaults. CELL_TEST_VERBOSE=1 prints the events and what is left.
#include <catch2/catch.hpp>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include "harness.h"
#include "sim_hal/world/pile.h"
#include "world_devices.h"

namespace pelletcell::cell::testing {

inline sim::Scene demo_pile(const CellConfig& config, int pellets, std::uint64_t seed) {
  sim::PileOptions options;
  options.pellets = pellets;
  options.seed = seed;
  return sim::generate_pile(options, config.pellet, config.bin, config.classification);
}

inline CellConfig with_passes(CellConfig config, std::vector<int> passes) {
  if (!passes.empty()) config.picking.scan_passes = std::move(passes);
  return config;
}

// The bin the CELL_BINS measurement cases run: "pellets seed p,p" (passes optional, else
// default_passes); nullopt when CELL_BINS is not set.
struct BinSpec {
  int pellets = 30;
  unsigned long long seed = 1;
  std::vector<int> passes;
  std::string text;  // CELL_BINS as given
};
inline std::optional<BinSpec> cell_bins_spec(const char* default_passes) {
  const char* spec = std::getenv("CELL_BINS");
  if (!spec) return std::nullopt;
  BinSpec bin;
  bin.text = spec;
  char passes_text[64];
  std::snprintf(passes_text, sizeof passes_text, "%s", default_passes);
  std::sscanf(spec, "%d %llu %63s", &bin.pellets, &bin.seed, passes_text);
  for (char* t = std::strtok(passes_text, ","); t; t = std::strtok(nullptr, ",")) bin.passes.push_back(std::atoi(t));
  return bin;
}

struct BinRun {
  CellConfig config;
  WorldCellDevices devices;
  MemoryJournalStore store;
  Recorder recorder;
  CellController controller;
  BinRun(int pellets, std::uint64_t seed, std::vector<int> passes = {})
      : BinRun(with_passes(sim_cell_config(), std::move(passes)), pellets, seed) {}
  BinRun(CellConfig cell, int pellets, std::uint64_t seed)
      : config(std::move(cell)),
        devices(config, demo_pile(config, pellets, seed), 11),
        controller(config, devices, store, recorder) {
    recorder.controller = &controller;
    devices.scan_speed_mm_s = config.picking.scan_speed_mm_s;
  }
  void run() {
    if (std::getenv("CELL_TEST_VERBOSE"))
      for (const auto& p : devices.world().pile().pellets)
        std::cerr << "initial " << p.id << " at " << p.pose.center_mm.transpose() << " axis " << p.pose.axis.transpose()
                  << " exposed " << p.exposed_fraction << "\n";
    REQUIRE(controller.command("start").empty());
    controller.run();
    if (!std::getenv("CELL_TEST_VERBOSE")) return;
    for (const auto& j : recorder.events)
      if (j["kind"] == "scan" || j["kind"] == "state" || j["kind"] == "recovery") std::cerr << j.dump() << "\n";
    for (const auto& e : devices.events())
      if (e.kind == sim::WorldEventKind::jammed || e.kind == sim::WorldEventKind::lost)
        std::cerr << sim::to_string(e.kind) << " " << e.pellet << " tube " << e.tube << " " << e.detail << "\n";
    for (const auto& e : devices.events())
      if (e.kind == sim::WorldEventKind::nudged)
        std::cerr << "nudged " << e.pellet << " t " << e.t_ns * 1e-9 << " by " << e.displacement_mm.transpose() << "\n";
    for (const auto& p : devices.world().pile().pellets)
      std::cerr << "left " << p.id << " at " << p.pose.center_mm.transpose() << " axis " << p.pose.axis.transpose()
                << " exposed " << p.exposed_fraction << "\n";
  }
};


}  // namespace pelletcell::cell::testing
