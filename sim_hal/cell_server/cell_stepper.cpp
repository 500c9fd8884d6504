#include "sim_hal/cell_server/cell_stepper.h"

#include <nlohmann/json.hpp>

#include "core/geometry/kuka.h"

namespace pelletcell::sim {
namespace {

bool changes_pile(WorldEventKind kind) {
  switch (kind) {
    case WorldEventKind::picked:     // left the bin on the cup
    case WorldEventKind::fell_back:  // came back
    case WorldEventKind::nudged:     // moved in the bin
      return true;
    default:
      return false;
  }
}

}  // namespace

CellStepper::CellStepper(Scene pile, const CellConfig& config, std::uint64_t seed, std::vector<FaultSpec> faults)
    : config_(config),
      T_flange_tcp_(to_isometry(config.gripper.T_flange_tcp)),
      world_(std::move(pile), config, cell_world_options(config), seed),
      faults_(std::move(faults)),
      fault_done_(faults_.size(), false) {
  pellets_initial_ = world_.pellets_in_bin();
}

StepOutcome CellStepper::step(std::int64_t t_ns, const Eigen::Isometry3d& T_base_flange, bool vacuum_on,
                              bool blow_off) {
  StepOutcome out;
  out.accepted = world_.step(t_ns, T_base_flange * T_flange_tcp_, vacuum_on, blow_off);
  if (!out.accepted) {
    ++rejected_steps_;
  } else {
    t_ns_ = t_ns;
  }
  out.inputs = {world_.vacuum_ok(), world_.part_present(), world_.vacuum_mbar(), {}};
  for (int k = 0; k < world_.tube_count(); ++k) out.inputs.mouth_interrupted.push_back(world_.mouth_beam_interrupted(k));
  out.events = world_.drain_events();
  for (const WorldEvent& e : out.events) {
    ++event_counts_[static_cast<std::size_t>(e.kind)];
    if (changes_pile(e.kind)) out.pile_changed = true;
  }
  collect_due_faults(t_ns, out.events, out);
  return out;
}

// Event counts are checked after each event in order, so "on sealed 2" fires in the step that
// brought the second seal even when several events arrive together.
void CellStepper::collect_due_faults(std::int64_t t_ns, const std::vector<WorldEvent>& events, StepOutcome& out) {
  std::array<std::uint64_t, kWorldEventKinds> before = event_counts_;
  for (const WorldEvent& e : events) --before[static_cast<std::size_t>(e.kind)];
  for (std::size_t i = 0; i < faults_.size(); ++i) {
    if (fault_done_[i]) continue;
    const FaultSpec& f = faults_[i];
    bool due = false;
    if (f.trigger == FaultTrigger::at_time) {
      due = static_cast<double>(t_ns) >= f.at_s * 1e9;
    } else {
      const std::size_t k = static_cast<std::size_t>(f.event);
      due = before[k] < static_cast<std::uint64_t>(f.event_count) &&
            event_counts_[k] >= static_cast<std::uint64_t>(f.event_count);
    }
    if (!due) continue;
    fault_done_[i] = true;
    apply(f, t_ns, out);
  }
}

void CellStepper::apply(const FaultSpec& fault, std::int64_t t_ns, StepOutcome& out) {
  ++faults_applied_;
  out.applied.push_back(fault);
  switch (fault.kind) {
    case FaultKind::leak: world_.inject_leak(t_ns, fault.arg); break;
    case FaultKind::slip: world_.inject_slip(t_ns); break;
    case FaultKind::rsi_silence:
    case FaultKind::modbus_down:
    case FaultKind::scanner_gap: out.device_faults.push_back(fault); break;
  }
}

ScanWorld CellStepper::scan_world() const {
  ScanWorld scan{world_.pile_solids(), config_.bin};
  if (const auto held = world_.held_pose()) scan.pellets.push_back(*held);
  return scan;
}

std::string CellStepper::truth_json() const {
  nlohmann::ordered_json j;
  j["pellets_initial"] = pellets_initial_;
  j["in_bin"] = world_.pellets_in_bin();
  if (const auto held = world_.held_pellet()) {
    j["held"] = *held;
  } else {
    j["held"] = nullptr;
  }
  nlohmann::ordered_json tubes = nlohmann::ordered_json::array();
  nlohmann::ordered_json jammed = nlohmann::ordered_json::array();
  for (int t = 0; t < world_.tube_count(); ++t) {
    tubes.push_back(world_.tube(t).contents);
    if (world_.tube(t).jammed_pellet) jammed.push_back(t);
  }
  j["tubes"] = tubes;
  j["jammed"] = jammed;
  j["lost"] = world_.lost_pellets();
  nlohmann::ordered_json events = nlohmann::ordered_json::object();
  for (std::size_t k = 0; k < kWorldEventKinds; ++k) {
    events[to_string(static_cast<WorldEventKind>(k))] = event_counts_[k];
  }
  j["events"] = events;
  j["faults_applied"] = faults_applied_;
  j["t_s"] = static_cast<double>(t_ns_) * 1e-9;
  return j.dump();
}

}  // namespace pelletcell::sim
