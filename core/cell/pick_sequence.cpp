// The pick sequence: pick one pellet of a batch (retries on shifted points), carry it over the
// next tube with room, release it upright; resolving the journal's open step before anything else
// moves. Every record is written before the robot acts on the step it names. The scan cycle
// around it (scan, batch, rescan, empty / nothing pickable) is in scan_cycle.cpp.
#include <algorithm>
#include <cmath>

#include "core/cell/controller_impl.h"
#include "core/common/error.h"
#include "core/geometry/kuka.h"

namespace pelletcell::cell {
namespace {

constexpr double kReleaseWaitMs = 300;   // the part must leave the cup within this after release
constexpr double kReleasePollMs = 20;
constexpr double kOnLineToleranceMm = 2; // "still on the approach line" after a restart

double distance_to_segment(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / std::max(ab.squaredNorm(), 1e-12), 0.0, 1.0);
  return (a + t * ab - p).norm();
}

}  // namespace

void CellController::Impl::home() {
  resolve_open_step();
  set_state(CellState::homing, "operator home");
  up_to_transfer_height();
  const Eigen::Isometry3d T_base_tcp = to_isometry(config.robot.home) * to_isometry(config.gripper.T_flange_tcp);
  move(T_base_tcp, transfer_speed());
  set_state(CellState::idle, "homed");
}

// A pellet the robot could pick but not put upright over every tube (no release pose with the
// flange inside the workspace and within the correction limits of the RSI start, e.g. a mantle
// pick needs a 90 deg turn) is not picked: holding it would end in a fault with a part on the
// cup. The planner's veto: it leaves the batch with this reason, and so does every pellet that
// would have waited for it.
std::string CellController::Impl::unreachable_release(const Detection& det, const PickCandidate& pick) const {
  const Reach reach = reach_from_config(config);
  const Eigen::Matrix3d R_start = (reach.T_base_flange_rsi_start * reach.T_flange_tcp).linear();
  const Eigen::Isometry3d T_pick = cup_for_pick(pick.pick_point_mm, pick.approach, det.pose.axis, R_start, R_start);
  const HeldPart part = held_part(T_pick, det.pose.center_mm, det.pose.axis.normalized());
  for (std::size_t tube = 0; tube < config.tubes.mouths_base_mm.size(); ++tube) {
    if (!reachable_release_pose(part, T_pick.linear(), config.tubes.mouths_base_mm[tube], config.pellet.length_mm,
                                config.picking.tube_release_height_mm, config.picking.transfer_height_mm, reach)) {
      return "no reachable upright release over tube " + std::to_string(tube) +
             " (workspace, robot.max_correction, robot.max_correction_angle)";
    }
  }
  return {};
}

std::optional<HeldPart> CellController::Impl::pick(const PlannedScan& scan, int detection) {
  const Detection& det = scan.detections[static_cast<std::size_t>(detection)];
  const PickCandidate& candidate = scan.plan.picks[static_cast<std::size_t>(detection)];
  const PickingPolicy& policy = config.picking;
  const std::vector<Eigen::Vector3d> points =
      attempt_points(candidate, det, std::max(1, policy.max_attempts), policy.retry_shift_mm);
  {
    std::lock_guard lock(mu);
    status.held_detection = detection;
  }
  set_state(CellState::picking, "pellet " + std::to_string(detection) + " of scan " + std::to_string(scan.index));
  const Reach reach = reach_from_config(config);
  const Eigen::Matrix3d R_start = (reach.T_base_flange_rsi_start * reach.T_flange_tcp).linear();
  for (std::size_t attempt = 0; attempt < points.size(); ++attempt) {
    checkpoint();
    const Eigen::Isometry3d T_pick = cup_for_pick(points[attempt], candidate.approach, det.pose.axis,
                                                  devices.tcp_pose().linear(), R_start);
    Eigen::Isometry3d T_pre = T_pick;
    T_pre.translation() += policy.approach_distance_mm * candidate.approach;
    if (attempt == 0) {
      Eigen::Isometry3d T_over = T_pre;
      T_over.translation().z() = std::max(policy.transfer_height_mm, T_pre.translation().z());
      up_to_transfer_height();
      move(T_over, transfer_speed());
    }
    move(T_pre, attempt == 0 ? transfer_speed() : policy.approach_speed_mm_s);

    JournalRecord begin;
    begin.kind = RecordKind::pick_begin;
    begin.pellet = detection;
    begin.attempt = static_cast<int>(attempt) + 1;
    begin.point_mm = points[attempt];
    begin.approach = candidate.approach.normalized();
    begin.pellet_center_mm = det.pose.center_mm;
    begin.pellet_axis = det.pose.axis.normalized();
    journal(begin);
    move(T_pick, policy.approach_speed_mm_s);
    devices.set_vacuum(true);
    if (devices.wait_vacuum_ok(policy.vacuum_timeout_ms)) {
      const HeldPart part = held_part(devices.tcp_pose(), det.pose.center_mm, det.pose.axis.normalized());
      JournalRecord picked;
      picked.kind = RecordKind::picked;
      picked.pellet = detection;
      picked.pellet_center_mm = part.center_tcp_mm;
      picked.pellet_axis = part.axis_tcp;
      journal(picked);
      emit("pick", {{"detection", detection}, {"attempt", begin.attempt}, {"ok", true}, {"reason", ""}});
      move(T_pre, policy.approach_speed_mm_s);
      if (!part_still_held()) {
        record_drop(detection, "lift");
        return std::nullopt;
      }
      return part;
    }
    devices.set_vacuum(false);
    JournalRecord failed;
    failed.kind = RecordKind::pick_failed;
    failed.pellet = detection;
    failed.why = "no vacuum within " + std::to_string(static_cast<int>(policy.vacuum_timeout_ms)) + " ms";
    journal(failed);
    emit("pick", {{"detection", detection}, {"attempt", begin.attempt}, {"ok", false}, {"reason", failed.why}});
    move(T_pre, policy.approach_speed_mm_s);
  }
  return std::nullopt;
}

CellController::Impl::InsertOutcome CellController::Impl::insert_held(const HeldPart& part, int pellet) {
  const std::optional<int> tube = tube_with_room();
  if (!tube) {
    set_state(CellState::tubes_full, "holding a part and every tube is full or marked: empty or clear one "
                                     "(mark it ok), then start");
    return InsertOutcome::no_tube;
  }
  const std::string which = "pellet " + std::to_string(pellet) + " to tube " + std::to_string(*tube);
  set_state(CellState::transfer, which);
  up_to_transfer_height();
  if (!part_still_held()) {
    record_drop(pellet, "lift");
    return InsertOutcome::dropped;
  }
  const Eigen::Vector3d mouth = config.tubes.mouths_base_mm[static_cast<std::size_t>(*tube)];
  const std::optional<Eigen::Isometry3d> T_reachable =
      reachable_release_pose(part, devices.tcp_pose().linear(), mouth, config.pellet.length_mm,
                             config.picking.tube_release_height_mm, config.picking.transfer_height_mm,
                             reach_from_config(config));
  if (!T_reachable) {
    throw LimitError("no reachable upright release of " + which +
                     " (workspace, robot.max_correction, robot.max_correction_angle)");
  }
  const Eigen::Isometry3d T_release = *T_reachable;
  Eigen::Isometry3d T_above = T_release;
  T_above.translation().z() = std::max(config.picking.transfer_height_mm, T_release.translation().z());
  move(T_above, transfer_speed());
  if (!part_still_held()) {
    record_drop(pellet, "transfer");
    return InsertOutcome::dropped;
  }
  checkpoint();
  set_state(CellState::inserting, which);
  move(T_release, config.picking.approach_speed_mm_s);
  if (!part_still_held()) {
    record_drop(pellet, "over tube");
    return InsertOutcome::dropped;
  }
  const bool in_tube = release_over(*tube, pellet);
  up_to_transfer_height();
  return in_tube ? InsertOutcome::inserted : InsertOutcome::lost_at_tube;
}

// The release step: valve off, blow-off, the part must leave the cup; then, with the tube's mouth
// light barrier wired, the pellet must pass it within picking.tube_pass_timeout_ms: the barrier
// counted an interruption since before the release and the beam is clear again. A pellet that
// missed the mouth never interrupts it; one stuck in the mouth keeps it interrupted. Either way it
// is not in the tube: journalled lost_at_tube, the tube marked jammed (skipped until the operator
// marks it ok), and the caller goes on with the next tube.
bool CellController::Impl::release_over(int tube, int pellet) {
  const std::size_t t = static_cast<std::size_t>(tube);
  const bool sensed = t < config.gripper.input_tube_mouth.size();
  GripperReading before = devices.gripper();
  if (sensed && t >= before.mouth_passes.size()) {  // a link just back: wait for polled inputs
    part_still_held();
    before = devices.gripper();
  }
  const std::uint64_t passes_before = t < before.mouth_passes.size() ? before.mouth_passes[t] : 0;
  JournalRecord begin;
  begin.kind = RecordKind::insert_begin;
  begin.pellet = pellet;
  begin.tube = tube;
  journal(begin);
  devices.set_vacuum(false);
  devices.blow_off();
  double waited = 0;
  while (part_still_held()) {
    if (waited >= kReleaseWaitMs) throw DeviceError("the part did not leave the cup over tube " + std::to_string(tube));
    devices.sleep_ms(kReleasePollMs);
    waited += kReleasePollMs;
  }
  {
    std::lock_guard lock(mu);
    status.held_detection.reset();
  }
  if (sensed) {
    const std::string why = wait_for_mouth_pass(tube, passes_before);
    if (!why.empty()) {
      record_lost_at_tube(tube, pellet, why);
      return false;
    }
  }
  JournalRecord done;
  done.kind = RecordKind::inserted;
  done.pellet = pellet;
  done.tube = tube;
  journal(done);
  emit("insert", {{"tube", tube}, {"fill", tube_fill(tube)}, {"detection", pellet}});
  return true;
}

// "" once the pellet passed tube's mouth beam (an interruption counted after passes_before and the
// beam clear again), else why not, after tube_pass_timeout_ms.
std::string CellController::Impl::wait_for_mouth_pass(int tube, std::uint64_t passes_before) {
  const std::size_t t = static_cast<std::size_t>(tube);
  const double timeout_ms = config.picking.tube_pass_timeout_ms;
  bool seen = false, blocked = false;
  for (double waited = 0;; waited += kReleasePollMs) {
    const GripperReading g = devices.gripper();
    if (g.connected && t < g.mouth_passes.size() && t < g.mouth_interrupted.size()) {
      seen = g.mouth_passes[t] > passes_before;
      blocked = g.mouth_interrupted[t];
      if (seen && !blocked) return {};
    }
    if (waited >= timeout_ms) break;
    devices.sleep_ms(kReleasePollMs);
  }
  const std::string after = std::to_string(static_cast<int>(timeout_ms)) + " ms after the part left the cup";
  if (blocked) return "mouth beam still interrupted " + after + ": a pellet stuck in the mouth";
  return "no pellet passed the mouth beam within " + after + ": it missed the tube or stuck above the beam";
}

void CellController::Impl::record_lost_at_tube(int tube, int pellet, const std::string& why) {
  JournalRecord lost;
  lost.kind = RecordKind::lost_at_tube;
  lost.pellet = pellet;
  lost.tube = tube;
  lost.why = why;
  journal(lost);
  emit("lost_at_tube", {{"tube", tube}, {"detection", pellet}, {"cause", why}});
  mark_tube_jammed(tube, why);
}

// Written after the lost_at_tube record: a restart between the two leaves the tube unmarked, and
// the next pellet released there is judged by the beam again.
void CellController::Impl::mark_tube_jammed(int tube, const std::string& cause) {
  JournalRecord mark;
  mark.kind = RecordKind::tube_mark;
  mark.tube = tube;
  mark.why = to_string(TubeMark::jammed);
  mark.cause = cause;
  journal(mark);
  emit("tube", {{"tube", tube}, {"mark", mark.why}, {"cause", cause}});
}

void CellController::Impl::record_drop(int pellet, const std::string& where) {
  JournalRecord r;
  r.kind = RecordKind::dropped;
  r.pellet = pellet;
  r.why = where;
  journal(r);
  {
    std::lock_guard lock(mu);
    status.held_detection.reset();
  }
  emit("drop", {{"detection", pellet}, {"where", where}});
  devices.set_vacuum(false);
}

// After a restart, a reset or a stop: the journal's last step is finished or undone by what the
// gripper reads, so a pellet is counted exactly once (docs/cell-controller.md, recovery).
void CellController::Impl::resolve_open_step() {
  const JournalTail tail = journal_tail(store.load_records());
  const GripperReading g = devices.gripper();
  if (!g.connected) throw DeviceError("gripper not connected");
  switch (tail.step) {
    case OpenStep::none:
      if (g.part_present) throw DeviceError("a part is on the cup but the journal has none open: remove it, then reset");
      devices.set_vacuum(false);
      return;
    case OpenStep::picking: {
      const JournalRecord& begin = *tail.pick_begin;
      if (g.part_present) {
        const HeldPart part = held_part(devices.tcp_pose(), begin.pellet_center_mm, begin.pellet_axis);
        JournalRecord picked;
        picked.kind = RecordKind::picked;
        picked.scan = begin.scan;
        picked.pellet = begin.pellet;
        picked.pellet_center_mm = part.center_tcp_mm;
        picked.pellet_axis = part.axis_tcp;
        journal(picked);
        emit("pick", {{"detection", begin.pellet}, {"attempt", begin.attempt}, {"ok", true}, {"reason", "recovered"}});
        retreat_along(begin);
        insert_held(part, begin.pellet);
        return;
      }
      devices.set_vacuum(false);
      JournalRecord failed;
      failed.kind = RecordKind::pick_failed;
      failed.scan = begin.scan;
      failed.pellet = begin.pellet;
      failed.why = "interrupted";
      journal(failed);
      emit("pick", {{"detection", begin.pellet}, {"attempt", begin.attempt}, {"ok", false}, {"reason", "interrupted"}});
      retreat_along(begin);
      up_to_transfer_height();
      return;
    }
    case OpenStep::held:
    case OpenStep::inserting: {
      const JournalRecord& begin = *tail.pick_begin;
      if (g.part_present) {
        const HeldPart part{tail.picked->pellet_center_mm, tail.picked->pellet_axis};
        retreat_along(begin);
        insert_held(part, begin.pellet);
        return;
      }
      const auto t = static_cast<std::size_t>(tail.tube);
      if (tail.step == OpenStep::inserting && tail.tube >= 0 && t < config.gripper.input_tube_mouth.size() &&
          t < g.mouth_interrupted.size() && g.mouth_interrupted[t]) {
        // Released before the restart and the mouth is blocked: it stuck there (a pass that was
        // not seen before the restart cannot be told from a clean one: that counts as inserted).
        record_lost_at_tube(tail.tube, begin.pellet, "mouth beam interrupted after a restart: a pellet stuck in the mouth");
      } else if (tail.step == OpenStep::inserting) {
        // Released over the tube before the restart: it went in, count it once.
        JournalRecord done;
        done.kind = RecordKind::inserted;
        done.scan = begin.scan;
        done.pellet = begin.pellet;
        done.tube = tail.tube;
        journal(done);
        emit("insert", {{"tube", tail.tube}, {"fill", tube_fill(tail.tube)}, {"detection", begin.pellet},
                        {"reason", "recovered"}});
      } else {
        record_drop(begin.pellet, "restart");
      }
      devices.set_vacuum(false);
      retreat_along(begin);
      up_to_transfer_height();
      return;
    }
  }
}

// Still on the approach line of that pick (at the part, or part-way up): back out along it first,
// so the tool does not drag through the pile.
void CellController::Impl::retreat_along(const JournalRecord& begin) {
  const Eigen::Isometry3d T_now = devices.tcp_pose();
  const Eigen::Vector3d pre = begin.point_mm + config.picking.approach_distance_mm * begin.approach;
  if (distance_to_segment(T_now.translation(), begin.point_mm, pre) > kOnLineToleranceMm) return;
  Eigen::Isometry3d T_pre = T_now;
  T_pre.translation() = pre;
  move(T_pre, config.picking.approach_speed_mm_s);
}

void CellController::Impl::move(const Eigen::Isometry3d& T_base_tcp, double speed_mm_s) {
  devices.move_linear(T_base_tcp, speed_mm_s);
}

void CellController::Impl::up_to_transfer_height() {
  Eigen::Isometry3d T = devices.tcp_pose();
  if (T.translation().z() >= config.picking.transfer_height_mm - 0.5) return;
  T.translation().z() = config.picking.transfer_height_mm;
  move(T, transfer_speed());
}

// A gripper link that is down (or just back, inputs not yet polled) reads "no part" without
// knowing: that is not a drop. The coupler keeps the vacuum valve as it is, so the check waits for
// a reading with fresh inputs; a link that stays down is a fault (vacuum kept, part on the cup).
bool CellController::Impl::part_still_held() {
  constexpr double kLinkRideOutMs = 5000;  // as the gripper driver's command ride-out
  constexpr double kLinkPollMs = 20;
  GripperReading g = devices.gripper();
  for (double waited = 0; !g.connected; waited += kLinkPollMs) {
    if (waited >= kLinkRideOutMs) {
      throw DeviceError("gripper not connected for " + std::to_string(static_cast<int>(kLinkRideOutMs)) +
                        " ms: cannot tell whether the part is still on the cup");
    }
    devices.sleep_ms(kLinkPollMs);
    g = devices.gripper();
  }
  return g.part_present;
}

double CellController::Impl::transfer_speed() const { return 0.8 * config.robot.max_speed_mm_s; }

int CellController::Impl::tube_fill(int tube) const {
  std::lock_guard lock(mu);
  const auto i = static_cast<std::size_t>(tube);
  return i < inventory.tube_fill.size() ? inventory.tube_fill[i] : 0;
}

int CellController::Impl::inventory_scans() const {
  std::lock_guard lock(mu);
  return inventory.counters.scans;
}

}  // namespace pelletcell::cell
