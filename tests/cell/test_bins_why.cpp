// Why a bin takes the scans it takes: per scan and per detection the planner's reason next to the
// world's truth at that moment (the pellet it matches, the centre and axis errors, what the
// world's pellet touches). A measurement, not a test: CELL_BINS="30 3 0,2" test_cell_bins "[.why]".
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>

#include "bin_run.h"
#include "core/geometry/cylinder_surface.h"

using namespace pelletcell;
using namespace pelletcell::cell;
using namespace pelletcell::cell::testing;

namespace {

double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(std::abs(a.normalized().dot(b.normalized())), 0.0, 1.0)) * 180 / 3.14159265358979;
}

}  // namespace

TEST_CASE("why each pellet of one bin waits (CELL_BINS)", "[.why]") {
  const auto bin = cell_bins_spec("0,2");
  if (!bin) return;
  BinRun run(bin->pellets, bin->seed, bin->passes);
  run.recorder.on_scan_hook = [&](int index, const std::vector<Detection>& dets, const PickPlan& plan) {
    const sim::Scene& pile = run.devices.world().pile();
    std::printf("scan %d: %zu detections, %zu in the world, batch", index, dets.size(), pile.pellets.size());
    for (int b : plan.batch) std::printf(" %d", b);
    std::printf("\n");
    std::vector<int> truth_of(dets.size(), -1);
    std::vector<char> matched(pile.pellets.size(), 0);
    for (std::size_t i = 0; i < dets.size(); ++i) {
      double best = 1e9;
      for (std::size_t k = 0; k < pile.pellets.size(); ++k) {
        const double e = (pile.pellets[k].pose.center_mm - dets[i].pose.center_mm).norm();
        if (e < best) best = e, truth_of[i] = static_cast<int>(k);
      }
      if (truth_of[i] >= 0) matched[static_cast<std::size_t>(truth_of[i])] = 1;
    }
    for (std::size_t i = 0; i < dets.size(); ++i) {
      const Detection& d = dets[i];
      const PickCandidate& c = plan.picks[i];
      const auto pos = std::find(plan.batch.begin(), plan.batch.end(), static_cast<int>(i));
      const int k = truth_of[i];
      const sim::PelletTruth* t = k >= 0 ? &pile.pellets[static_cast<std::size_t>(k)] : nullptr;
      std::printf("  det %2zu %-8s c (%.1f %.1f %.1f) tilt %4.1f fit %.3f axial %s+-%.1f run [%.1f %.1f] exp %.2f", i,
                  to_string(d.cls).data(), d.pose.center_mm.x(), d.pose.center_mm.y(), d.pose.center_mm.z(),
                  tilt_deg(d.pose.axis), d.fit_rms_mm, d.axial_position_observed ? "seen" : "NOT", d.axial_uncertainty_mm,
                  d.observed_run_lo_mm, d.observed_run_hi_mm, c.exposed);
      if (t) {
        std::printf(" | truth id %d err %.2f mm %.2f deg exp %.2f", t->id,
                    (t->pose.center_mm - d.pose.center_mm).norm(), angle_deg(t->pose.axis, d.pose.axis),
                    t->exposed_fraction);
        std::string touch;
        for (const sim::PelletTruth& o : pile.pellets) {
          if (o.id == t->id) continue;
          const auto samples = sample_surface(o.pose, 1.0);
          double gap = 1e9;
          for (const auto& p : samples) gap = std::min(gap, surface_distance(t->pose, p));
          if (gap < 1.0) touch += " " + std::to_string(o.id) + (o.pose.center_mm.z() > t->pose.center_mm.z() ? "^" : "");
        }
        if (!touch.empty()) std::printf(" touches%s", touch.c_str());
      }
      if (pos != plan.batch.end()) {
        std::printf(" | BATCH #%td", pos - plan.batch.begin());
        if (c.turn_deg != 0) std::printf(" turned %.0f", c.turn_deg);
        if (!c.after.empty()) {
          std::printf(" after");
          for (int a : c.after) std::printf(" %d", a);
        }
      } else {
        std::printf(" | %s%s", c.pickable ? "pickable, waits: " : "", c.pickable ? c.waits.c_str() : c.reason.c_str());
      }
      std::printf("\n");
    }
    for (std::size_t k = 0; k < pile.pellets.size(); ++k) {
      if (matched[k]) continue;
      const sim::PelletTruth& t = pile.pellets[k];
      std::printf("  undetected id %d at (%.1f %.1f %.1f) tilt %.1f exp %.2f\n", t.id, t.pose.center_mm.x(),
                  t.pose.center_mm.y(), t.pose.center_mm.z(), tilt_deg(t.pose.axis), t.exposed_fraction);
    }
    std::fflush(stdout);
  };
  std::vector<std::pair<std::int64_t, Eigen::Isometry3d>> move_starts;
  run.devices.before_move = [&](WorldCellDevices& d) { move_starts.emplace_back(d.now_ns(), d.tcp_pose()); };
  run.run();
  for (const auto& e : run.devices.events()) {
    if (e.kind != sim::WorldEventKind::nudged) continue;
    for (std::size_t m = 0; m + 1 < move_starts.size(); ++m)
      if (move_starts[m].first <= e.t_ns && move_starts[m + 1].first > e.t_ns) {
        const auto& a = move_starts[m].second;
        const auto& b = move_starts[m + 1].second;
        std::printf("nudge of %d during the move from (%.1f %.1f %.1f) z-axis (%.2f %.2f %.2f) to (%.1f %.1f %.1f) z-axis (%.2f %.2f %.2f)\n",
                    e.pellet, a.translation().x(), a.translation().y(), a.translation().z(), a.linear()(0, 2),
                    a.linear()(1, 2), a.linear()(2, 2), b.translation().x(), b.translation().y(), b.translation().z(),
                    b.linear()(0, 2), b.linear()(1, 2), b.linear()(2, 2));
      }
  }
  for (const auto& j : run.recorder.events)
    if (j["kind"] == "recovery" || (j["kind"] == "state" && run.recorder.stop_at.count(j["to"].get<std::string>())))
      std::cout << j.dump() << "\n";
  // What the cell was doing when the world pushed a pellet (the last state change before it).
  for (const auto& e : run.devices.events()) {
    if (e.kind != sim::WorldEventKind::nudged) continue;
    std::string doing;
    for (const auto& j : run.recorder.events)
      if (j["kind"] == "state" && j["t_ns"].get<std::int64_t>() <= e.t_ns) doing = j["to"].get<std::string>() + " " + j["cause"].get<std::string>();
    std::printf("nudged id %d t %.3f by %.2f mm (%s) while %s\n", e.pellet, e.t_ns * 1e-9, e.displacement_mm.norm(),
                e.detail.c_str(), doing.c_str());
  }
  const CellStatus s = run.controller.status();
  std::cout << "inserted " << s.counters.inserted << " scans " << s.counters.scans << " in the world "
            << run.devices.world().pile().pellets.size() << "\n";
}
