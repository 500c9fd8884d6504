// The scan cycle: scan and plan, pick the batch, rescan; the bin-empty and nothing-pickable
// decisions and the recovery scans between them (docs/cell-controller.md, "Scans, views, empty vs
// nothing pickable"). The pick itself, transfer and insert are in pick_sequence.cpp.
#include <algorithm>
#include <cmath>
#include <map>

#include "core/cell/controller_impl.h"
#include "core/cell/empty_proof.h"
#include "core/cell/scan_views.h"

namespace pelletcell::cell {
namespace {

// The bin counts as empty when fewer than this many 1 mm cells inside the walls hold points
// higher than kAboveFloorMm over the floor: a pellet fills ~150 cells, stray outliers one each.
constexpr int kEmptyBinMaxCells = 20;
constexpr double kAboveFloorMm = 2.0;
constexpr double kWallMarginMm = 2.0;
constexpr int kCellMinPoints = 3;

double ms_between(std::int64_t from_ns, std::int64_t to_ns) { return static_cast<double>(to_ns - from_ns) * 1e-6; }

int points_above_floor_cells(const PointCloud& cloud, const BinSpec& bin) {
  std::map<std::pair<int, int>, int> cells;
  for (const Eigen::Vector3f& p : cloud.points_base_mm) {
    if (p.x() < bin.x_min_mm + kWallMarginMm || p.x() > bin.x_max_mm - kWallMarginMm) continue;
    if (p.y() < bin.y_min_mm + kWallMarginMm || p.y() > bin.y_max_mm - kWallMarginMm) continue;
    if (p.z() < bin.floor_z_mm + kAboveFloorMm) continue;
    ++cells[{static_cast<int>(std::floor(p.x())), static_cast<int>(std::floor(p.y()))}];
  }
  return static_cast<int>(std::count_if(cells.begin(), cells.end(),
                                        [](const auto& cell) { return cell.second >= kCellMinPoints; }));
}

}  // namespace

void CellController::Impl::run_cycle() {
  resolve_open_step();
  // Since the last batch: the recovery views tried, the passes of the scans that saw nothing at
  // all, and whether any scan saw something (then the bin is not empty, whatever a later view says).
  std::vector<int> tried, empty_passes;
  bool saw_something = false;
  int recovery = 0;
  int turned_picks = 0;  // turned-cup recovery picks since the last batch (bounded like rescans)
  std::vector<int> passes = config.picking.scan_passes;
  while (true) {
    checkpoint();
    if (!tube_with_room()) {
      set_state(CellState::tubes_full, "every tube is full or marked: empty or clear one (mark it ok), then start");
      return;
    }
    const PlannedScan scan = scan_and_plan(passes);
    if (scan.plan.batch.empty()) {
      // Empty only when the views that saw nothing cover the whole floor between them: each view
      // leaves a strip beside a wall in its laser's or detector's shadow (scan_views.h).
      const bool looks_empty = scan.detections.empty() && bin_looks_empty(scan);
      saw_something = saw_something || !looks_empty;
      if (looks_empty) empty_passes.insert(empty_passes.end(), passes.begin(), passes.end());
      if (!saw_something && floor_coverage(config, empty_passes).complete()) {
        set_state(CellState::bin_empty, "no detections and " + std::to_string(scan.points_above_floor) +
                                            " occupied cells above the floor, the whole floor seen in " +
                                            std::to_string(recovery + 1) + " scans");
        return;
      }
      // A wall-blocked pellet first: turning the cup on its mantle changes more than another view.
      if (!scan.detections.empty() && turned_picks < config.picking.max_recovery_scans) {
        ++turned_picks;
        const RecoveryPick turned = pick_turned(scan, false);
        if (turned == RecoveryPick::no_tube) return;
        if (turned != RecoveryPick::none) {  // the pile changed (or the cup touched it): look again
          tried.clear();
          empty_passes.clear();
          saw_something = false;
          passes = config.picking.scan_passes;
          continue;
        }
      }
      std::vector<int> next = next_recovery_passes(config.picking.scan_passes, tried);
      // An empty-looking bin still needs its dark strips seen, from whatever view is left.
      if (next.empty() && !saw_something) next = config.picking.scan_passes;
      if (recovery < config.picking.max_recovery_scans && !next.empty()) {
        ++recovery;
        tried.insert(tried.end(), next.begin(), next.end());
        passes = next;
        continue;
      }
      set_state(CellState::nothing_pickable,
                std::to_string(scan.detections.size()) + " detections, none pickable after " +
                    std::to_string(recovery) + " recovery scans: scan or start retries, stop ends");
      return;
    }
    tried.clear();
    empty_passes.clear();
    saw_something = false;
    passes = config.picking.scan_passes;
    recovery = 0;
    turned_picks = 0;
    const int limit = config.picking.max_picks_per_scan > 0
                          ? std::min<int>(config.picking.max_picks_per_scan, static_cast<int>(scan.plan.batch.size()))
                          : static_cast<int>(scan.plan.batch.size());
    const CellCounters before = inventory_counters();
    for (int i = 0; i < limit; ++i) {
      {
        std::lock_guard lock(mu);
        status.batch_left = limit - i;
      }
      checkpoint();
      if (!tube_with_room()) break;  // the loop's head reports tubes_full
      const int detection = scan.plan.batch[static_cast<std::size_t>(i)];
      const std::optional<HeldPart> part = pick(scan, detection);
      if (!part) break;  // failed or dropped: the pile may have moved, rescan
      const InsertOutcome outcome = insert_held(*part, detection);
      if (outcome == InsertOutcome::no_tube) return;
      if (outcome == InsertOutcome::dropped) break;
    }
    if (!scan.empty_once_picked.empty()) {
      const int n = static_cast<int>(scan.plan.batch.size());
      if (batch_went_cleanly(scan, limit, before)) {
        set_state(CellState::bin_empty, "inferred from scan " + std::to_string(scan.index) + ": " +
                                            scan.empty_once_picked + "; its " + std::to_string(n) +
                                            " picks each at the first attempt, all inserted");
        return;
      }
    }
    if (!scan.only_unpickable_left.empty() && batch_went_cleanly(scan, limit, before)) {
      // Neither the normal rescan nor a recovery view can change a pose the cup cannot reach.
      set_state(CellState::nothing_pickable, "inferred from scan " + std::to_string(scan.index) + ": " +
                                                 scan.only_unpickable_left +
                                                 ": scan or start retries, stop ends");
      return;
    }
    if (config.picking.turned_after_batch && batch_went_cleanly(scan, limit, before) &&
        pick_turned(scan, true) == RecoveryPick::no_tube) {
      return;
    }
  }
}

// What a scan proved still holds after its batch only if the picks changed nothing else: each at
// its first attempt (a failed one may have pushed a pellet), inserted (a pellet lost at a tube is
// not), nothing dropped, the whole batch done.
bool CellController::Impl::batch_went_cleanly(const PlannedScan& scan, int limit, const CellCounters& before) const {
  const CellCounters after = inventory_counters();
  const int n = static_cast<int>(scan.plan.batch.size());
  return limit == n && after.picks_attempted == before.picks_attempted + n && after.inserted == before.inserted + n &&
         after.failed_picks == before.failed_picks && after.dropped == before.dropped;
}

CellCounters CellController::Impl::inventory_counters() const {
  std::lock_guard lock(mu);
  return inventory.counters;
}

PlannedScan CellController::Impl::scan_and_plan(int pass) {
  return scan_and_plan(pass == 0 ? config.picking.scan_passes : std::vector<int>{pass});
}

PlannedScan CellController::Impl::scan_and_plan(const std::vector<int>& passes) {
  PlannedScan out;
  out.index = inventory_scans();
  const bool normal = passes == config.picking.scan_passes;
  std::string which;
  for (int p : passes) which += (which.empty() ? "" : "+") + std::to_string(p);
  set_state(CellState::scanning, normal ? "scan " + std::to_string(out.index) + " (passes " + which + ")"
                                        : "recovery scan " + std::to_string(out.index) + ", pass " + which);
  const ScanData data = scan_passes(devices, passes);
  set_state(CellState::detecting, std::to_string(data.cloud.size()) + " points");
  const std::int64_t t0 = devices.now_ns();
  DetectionParams params = detection_params;
  params.views = data.views;  // tells a shadow from free floor beside ends and rims
  out.detections = detector->detect(data.cloud, params);
  out.plan = plan_picks(data.cloud, out.detections, pick_params, [&](int d, const PickCandidate& pick) {
    return unreachable_release(out.detections[static_cast<std::size_t>(d)], pick);
  });
  std::string proof_note;  // in the scan event: why the batch does or does not empty the bin
  if (config.picking.infer_empty && !out.plan.batch.empty()) {
    const EmptyProof proof = empty_once_picked(config, data.cloud, out.detections, out.plan.batch, passes);
    proof_note = (proof.holds ? "holds: " : "not: ") + proof.why;
    if (proof.holds) out.empty_once_picked = proof.why;
    if (!proof.holds && out.plan.batch.size() < out.detections.size()) {
      const EmptyProof left = only_unpickable_left(config, pick_params, data.cloud, out.detections, out.plan, passes);
      if (left.holds) {
        out.only_unpickable_left = left.why;
        proof_note += "; after the batch: " + left.why;
      }
    }
  }
  const double compute_ms = ms_between(t0, devices.now_ns());
  out.points_above_floor = points_above_floor_cells(data.cloud, config.bin);

  const int pickable = static_cast<int>(
      std::count_if(out.plan.picks.begin(), out.plan.picks.end(), [](const PickCandidate& c) { return c.pickable; }));
  JournalRecord r;
  r.kind = RecordKind::scan;
  r.scan = out.index;
  r.points = static_cast<int>(data.cloud.size());
  r.detections = static_cast<int>(out.detections.size());
  r.pickable = pickable;
  r.batch = static_cast<int>(out.plan.batch.size());
  r.compute_ms = compute_ms;
  current_scan = out.index;
  journal(r);
  nlohmann::json not_pickable = nlohmann::json::object();
  for (std::size_t i = 0; i < out.plan.picks.size(); ++i) {
    if (!out.plan.picks[i].pickable) not_pickable[std::to_string(i)] = out.plan.picks[i].reason;
  }
  nlohmann::json scan_event = {{"index", out.index}, {"pass", passes.front()}, {"passes", passes},
                                {"points", r.points}, {"detections", r.detections}, {"pickable", pickable},
                                {"batch", out.plan.batch}, {"compute_ms", compute_ms}, {"not_pickable", not_pickable}};
  if (!proof_note.empty()) scan_event["empty_proof"] = proof_note;
  emit("scan", std::move(scan_event));
  observer.on_scan(out.index, data, out.detections, out.plan);
  return out;
}

bool CellController::Impl::bin_looks_empty(const PlannedScan& scan) const {
  return scan.points_above_floor < kEmptyBinMaxCells;
}

}  // namespace pelletcell::cell
