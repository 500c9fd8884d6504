// Nothing-pickable recovery beyond other views: a wall-blocked pellet picked on its mantle turned
// toward the bin centre (turned_pick.h). Journalled as an ordinary pick (pick_begin carries the
// point and approach), so a restart resolves it like any other. After a batch that went cleanly
// the same scan still shows a wall-blocked pellet the batch could not have moved, so it is picked
// then, instead of after a rescan that would only show it again.
#include "core/cell/controller_impl.h"
#include "core/cell/empty_proof.h"
#include "core/cell/turned_pick.h"

namespace pelletcell::cell {

// after_batch false: the nothing-pickable recovery, one pick (the pile changed: look again).
// after_batch true: every wall-blocked pellet the batch and the turned picks before it left
// untouched, until one fails.
CellController::Impl::RecoveryPick CellController::Impl::pick_turned(const PlannedScan& scan, bool after_batch) {
  PickPlan done = scan.plan;  // the batch, then each turned pick made after it
  RecoveryPick result = RecoveryPick::none;
  for (std::size_t d = 0; d < scan.plan.picks.size(); ++d) {
    const PickCandidate& refused = scan.plan.picks[d];
    if (refused.pickable || refused.reason.find("bin wall") == std::string::npos) continue;
    if (after_batch && !untouched_by_batch(scan.detections, done, static_cast<int>(d), pick_params)) continue;
    const std::optional<TurnedPick> turned = turned_mantle_pick(scan.detections, static_cast<int>(d), pick_params);
    if (!turned) continue;
    PickCandidate candidate = turned->candidate;
    candidate.exposed = refused.exposed;
    if (!unreachable_release(scan.detections[d], candidate).empty()) continue;
    if (after_batch) {
      checkpoint();
      if (!tube_with_room()) return result;
    }
    PlannedScan one = scan;
    one.plan.picks[d] = candidate;
    one.plan.batch = {static_cast<int>(d)};
    nlohmann::json event = {{"action", "turned_pick"}, {"detection", d}, {"turn_deg", turned->turn_deg},
                            {"why", refused.reason}};
    if (after_batch) event["after_batch"] = true;
    emit("recovery", event);
    const std::optional<HeldPart> part = pick(one, static_cast<int>(d));
    if (!part) return RecoveryPick::failed;
    const InsertOutcome outcome = insert_held(*part, static_cast<int>(d));
    if (outcome == InsertOutcome::no_tube) return RecoveryPick::no_tube;
    if (!after_batch) return RecoveryPick::picked;
    if (outcome == InsertOutcome::dropped) return RecoveryPick::failed;
    done.picks[d] = candidate;
    done.batch.push_back(static_cast<int>(d));
    result = RecoveryPick::picked;
  }
  return result;
}

}  // namespace pelletcell::cell
