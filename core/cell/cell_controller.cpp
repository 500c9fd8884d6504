// The controller's frame: operator commands, the state with its cause, events, the journal
// bookkeeping, faults and stops, and the run loop that performs one requested activity at a time.
// The scan cycle is in scan_cycle.cpp, the pick sequence in pick_sequence.cpp.
#include <algorithm>
#include <array>

#include "core/cell/controller_impl.h"
#include "core/common/error.h"

namespace pelletcell::cell {

const char* to_string(CellState state) {
  switch (state) {
    case CellState::idle: return "idle";
    case CellState::homing: return "homing";
    case CellState::scanning: return "scanning";
    case CellState::detecting: return "detecting";
    case CellState::picking: return "picking";
    case CellState::transfer: return "transfer";
    case CellState::inserting: return "inserting";
    case CellState::nothing_pickable: return "nothing_pickable";
    case CellState::paused: return "paused";
    case CellState::stopping: return "stopping";
    case CellState::faulted: return "faulted";
    case CellState::bin_empty: return "bin_empty";
    case CellState::tubes_full: return "tubes_full";
  }
  return "?";
}

namespace {

bool is_moving(CellState s) {
  return s == CellState::homing || s == CellState::scanning || s == CellState::detecting ||
         s == CellState::picking || s == CellState::transfer || s == CellState::inserting ||
         s == CellState::stopping;
}

DetectionParams detection_params_from(const CellConfig& config) {
  DetectionParams p;
  p.pellet = config.pellet;
  p.bin = config.bin;
  p.classification = config.classification;
  return p;
}

}  // namespace

CellController::Impl::Impl(const CellConfig& config_in, CellDevices& devices_in, JournalStore& store_in,
                           CellObserver& observer_in)
    : config(config_in),
      devices(devices_in),
      store(store_in),
      observer(observer_in),
      detector(make_detector("model")),
      detection_params(detection_params_from(config_in)),
      pick_params(pick_params_from_config(config_in)) {
  const auto tubes = config.tubes.mouths_base_mm.size();
  inventory.tube_fill.assign(tubes, 0);
  inventory.tube_marks.assign(tubes, TubeMark::ok);
  status.tube_fill = inventory.tube_fill;
}

std::string CellController::Impl::command(std::string_view name) {
  std::unique_lock lock(mu);
  const CellState s = status.state;
  const bool busy = is_moving(s) || s == CellState::paused || requested.has_value() || active;
  const std::string state_name = to_string(s);
  const auto request = [&](Activity activity) {
    requested = activity;
    wake.notify_all();
    return std::string();
  };
  if (name == "shutdown") {
    shutdown_requested = true;
    wake.notify_all();
    lock.unlock();
    if (busy) devices.stop_motion();
    return "";
  }
  if (s == CellState::faulted && name != "reset") return "faulted (" + status.fault + "): reset first";
  if (name == "start") {
    if (busy) return "busy: " + state_name;
    return request(Activity::cycle);
  }
  if (name == "scan") {
    if (busy) return "busy: " + state_name;
    return request(s == CellState::nothing_pickable ? Activity::cycle : Activity::scan_once);
  }
  if (name == "home") {
    if (busy) return "busy: " + state_name;
    return request(Activity::home);
  }
  if (name == "reset") {
    if (s != CellState::faulted) return "not faulted: " + state_name;
    if (requested) return "reset already requested";
    return request(Activity::reset);
  }
  if (name == "pause") {
    if (s == CellState::paused || pause_requested) return "already paused";
    if (!is_moving(s) || s == CellState::stopping) return "nothing to pause: " + state_name;
    pause_requested = true;
    return "";
  }
  if (name == "resume") {
    if (s != CellState::paused && !pause_requested) return "not paused: " + state_name;
    pause_requested = false;
    wake.notify_all();
    return "";
  }
  if (name == "stop") {
    if (!busy) return s == CellState::idle ? "already idle" : request(Activity::go_idle);
    if (requested && !active && !is_moving(s) && s != CellState::paused) {
      requested.reset();  // not started yet: nothing to decelerate
      return "";
    }
    stop_requested = true;
    pause_requested = false;
    wake.notify_all();
    lock.unlock();
    devices.stop_motion();
    return "";
  }
  return "unknown command \"" + std::string(name) + "\" (start pause resume stop home scan reset shutdown)";
}

void CellController::Impl::run() {
  try {
    recover_inventory();
  } catch (const Error& e) {
    enter_fault(std::string("journal: ") + e.what());
  }
  while (true) {
    const Activity activity = wait_for_activity();
    if (activity == Activity::none) break;
    perform(activity);
  }
  keep_vacuum_only_if_holding();
  set_state(CellState::idle, "shutdown");
}

Activity CellController::Impl::wait_for_activity() {
  std::unique_lock lock(mu);
  while (true) {
    if (!tube_mark_requests.empty()) {
      lock.unlock();
      try {
        apply_tube_marks();
      } catch (const Error& e) {
        enter_fault(std::string("journal: ") + e.what());
      }
      lock.lock();
      continue;
    }
    if (shutdown_requested) return Activity::none;
    if (requested) {
      const Activity a = *requested;
      requested.reset();
      stop_requested = false;
      pause_requested = false;
      active = true;
      return a;
    }
    wake.wait(lock);
  }
}

void CellController::Impl::perform(Activity activity) {
  const auto stopped = [&] {
    std::lock_guard lock(mu);
    return stop_requested || shutdown_requested;
  };
  try {
    switch (activity) {
      case Activity::cycle: run_cycle(); break;
      case Activity::home: home(); break;
      case Activity::scan_once: {
        resolve_open_step();
        const PlannedScan scan = scan_and_plan(0);
        if (scan.detections.empty() && bin_looks_empty(scan)) {
          set_state(CellState::bin_empty, "scan: no detections, bin looks empty");
        } else {
          set_state(CellState::idle, "scan done: " + std::to_string(scan.plan.batch.size()) + " in the batch");
        }
        break;
      }
      case Activity::reset: {
        const GripperReading g = devices.gripper();
        if (!g.connected) throw DeviceError("reset: gripper not connected");
        (void)devices.tcp_pose();
        if (!recovered) recover_inventory();
        Activity resume = Activity::none;
        {
          std::lock_guard lock(mu);
          resume = interrupted_activity;
          interrupted_activity = Activity::none;
          status.fault.clear();
        }
        set_state(CellState::idle, "reset: devices answer");
        if (resume == Activity::cycle) {
          run_cycle();
        } else {
          resolve_open_step();
        }
        break;
      }
      case Activity::go_idle: set_state(CellState::idle, "operator stop"); break;
      case Activity::none: break;
    }
  } catch (const StopRequested&) {
    stop_safely("operator stop");
  } catch (const ShutdownRequested&) {
    stop_safely("shutdown");
  } catch (const MotionInterrupted& e) {
    if (stopped()) {
      stop_safely("operator stop");
    } else {
      if (activity != Activity::reset) {
        std::lock_guard lock(mu);
        interrupted_activity = activity;
      }
      enter_fault(e.what());
    }
  } catch (const Error& e) {
    if (activity != Activity::reset) {
      std::lock_guard lock(mu);
      interrupted_activity = activity;
    }
    enter_fault(e.what());
  }
  std::lock_guard lock(mu);
  status.held_detection.reset();
  status.batch_left = 0;
  active = false;
}

// Safe state shared by faults and stops: motion stopped, vacuum left on whenever a part may be on
// the cup (or the gripper cannot tell), off otherwise.
void CellController::Impl::keep_vacuum_only_if_holding() noexcept {
  try {
    const GripperReading g = devices.gripper();
    const OpenStep open = journal_tail(store.load_records()).step;
    const bool maybe_holding = g.part_present || open == OpenStep::held || open == OpenStep::inserting;
    if (g.connected && !maybe_holding) devices.set_vacuum(false);
  } catch (const std::exception&) {
    // The gripper or the store is unreachable: leave the valves as they are (the coupler keeps them).
  }
}

void CellController::Impl::enter_fault(const std::string& cause) {
  devices.stop_motion();
  keep_vacuum_only_if_holding();
  {
    std::lock_guard lock(mu);
    status.fault = cause;
  }
  emit("fault", {{"cause", cause}});
  set_state(CellState::faulted, cause);
}

void CellController::Impl::stop_safely(const std::string& cause) {
  set_state(CellState::stopping, cause);
  devices.stop_motion();
  keep_vacuum_only_if_holding();
  set_state(CellState::idle, cause);
}

void CellController::Impl::checkpoint() {
  std::unique_lock lock(mu);
  if (shutdown_requested) throw ShutdownRequested{};
  if (stop_requested) throw StopRequested{};
  if (!tube_mark_requests.empty()) {
    lock.unlock();
    apply_tube_marks();
    lock.lock();
  }
  if (!pause_requested) return;
  const CellState before = status.state;
  lock.unlock();
  set_state(CellState::paused, "operator pause");
  lock.lock();
  wake.wait(lock, [&] { return !pause_requested || stop_requested || shutdown_requested; });
  if (shutdown_requested) throw ShutdownRequested{};
  if (stop_requested) throw StopRequested{};
  lock.unlock();
  set_state(before, "operator resume");
}

CellState CellController::Impl::state() const {
  std::lock_guard lock(mu);
  return status.state;
}

void CellController::Impl::set_state(CellState to, const std::string& cause) {
  const std::int64_t now = devices.now_ns();
  CellState from;
  {
    std::lock_guard lock(mu);
    from = status.state;
    status.state = to;
    status.cause = cause;
    status.since_ns = now;
    // A resting state ends the activity as far as commands are concerned.
    if (!is_moving(to) && to != CellState::paused) active = false;
  }
  emit("state", {{"from", to_string(from)}, {"to", to_string(to)}, {"cause", cause}});
}

void CellController::Impl::emit(const std::string& kind, nlohmann::json fields) {
  CellEvent event;
  event.seq = next_event_seq++;
  event.t_ns = devices.now_ns();
  event.kind = kind;
  fields["kind"] = kind;
  fields["seq"] = event.seq;
  fields["t_ns"] = event.t_ns;
  event.json = fields.dump();
  observer.on_event(event);
}

void CellController::Impl::journal(JournalRecord record) {
  record.seq = next_seq;
  record.t_ns = devices.now_ns();
  if (record.scan < 0) record.scan = current_scan;
  store.append(record);  // durable before anything acts on it; throws on failure
  ++next_seq;
  const int tubes = static_cast<int>(config.tubes.mouths_base_mm.size());
  InventorySnapshot snapshot;
  {
    std::lock_guard lock(mu);
    inventory = replay(inventory, {record}, tubes);
    status.counters = inventory.counters;
    status.tube_fill = inventory.tube_fill;
    snapshot = inventory;
  }
  if (record.kind == RecordKind::inserted || record.kind == RecordKind::dropped ||
      record.kind == RecordKind::tube_mark || record.kind == RecordKind::scan) {
    store.save_snapshot(snapshot);
  }
}

void CellController::Impl::recover_inventory() {
  const std::vector<JournalRecord> records = store.load_records();
  for (std::size_t i = 1; i < records.size(); ++i) {
    if (records[i].seq <= records[i - 1].seq) {
      throw FileFormatError("journal: record seq " + std::to_string(records[i].seq) + " does not follow " +
                            std::to_string(records[i - 1].seq));
    }
  }
  const std::uint64_t last_seq = records.empty() ? 0 : records.back().seq;
  InventorySnapshot base;
  if (const auto snapshot = store.load_snapshot()) {
    // A snapshot ahead of the journal means the journal lost records; replaying a complete
    // journal from the start is then the better truth.
    const bool complete = !records.empty() && records.front().seq == 1;
    if (snapshot->journal_seq <= last_seq || !complete) base = *snapshot;
  }
  const int tubes = static_cast<int>(config.tubes.mouths_base_mm.size());
  const InventorySnapshot derived = replay(base, records, tubes);
  next_seq = std::max(last_seq, derived.journal_seq) + 1;
  current_scan = derived.counters.scans - 1;
  {
    std::lock_guard lock(mu);
    inventory = derived;
    status.counters = derived.counters;
    status.tube_fill = derived.tube_fill;
  }
  recovered = true;
  const JournalTail tail = journal_tail(records);
  set_state(CellState::idle, "recovered " + std::to_string(records.size()) + " journal records, open step " +
                                 to_string(tail.step));
}

std::optional<int> CellController::Impl::tube_with_room() const {
  std::lock_guard lock(mu);
  for (std::size_t i = 0; i < inventory.tube_fill.size(); ++i) {
    if (inventory.tube_marks[i] == TubeMark::ok && inventory.tube_fill[i] < config.tubes.capacity) {
      return static_cast<int>(i);
    }
  }
  return std::nullopt;
}

void CellController::Impl::apply_tube_marks() {
  std::vector<TubeMarkRequest> marks;
  {
    std::lock_guard lock(mu);
    marks.swap(tube_mark_requests);
  }
  for (const TubeMarkRequest& m : marks) {
    JournalRecord r;
    r.kind = RecordKind::tube_mark;
    r.tube = m.tube;
    r.why = m.emptied ? "emptied" : to_string(m.mark);
    journal(r);
    emit("tube", {{"tube", m.tube}, {"mark", r.why}});
  }
}

// ---------------------------------------------------------------------------------------------

CellController::CellController(const CellConfig& config, CellDevices& devices, JournalStore& store,
                               CellObserver& observer)
    : impl_(std::make_unique<Impl>(config, devices, store, observer)) {}

CellController::~CellController() = default;

void CellController::run() { impl_->run(); }

std::string CellController::command(std::string_view name) { return impl_->command(name); }

CellStatus CellController::status() const {
  std::lock_guard lock(impl_->mu);
  return impl_->status;
}

std::vector<TubeInfo> CellController::tubes() const {
  std::lock_guard lock(impl_->mu);
  std::vector<TubeInfo> out;
  for (std::size_t i = 0; i < impl_->inventory.tube_fill.size(); ++i) {
    out.push_back({impl_->inventory.tube_fill[i], impl_->config.tubes.capacity, impl_->inventory.tube_marks[i]});
  }
  return out;
}

std::string CellController::mark_tube(int tube, TubeMark mark, bool emptied) {
  std::lock_guard lock(impl_->mu);
  const int count = static_cast<int>(impl_->inventory.tube_fill.size());
  if (tube < 0 || tube >= count) return "no tube " + std::to_string(tube) + " (0.." + std::to_string(count - 1) + ")";
  if (emptied && mark != TubeMark::ok) return "an emptied tube is marked ok";
  impl_->tube_mark_requests.push_back({tube, mark, emptied});
  impl_->wake.notify_all();
  return "";
}

}  // namespace pelletcell::cell
