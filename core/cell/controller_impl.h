#pragma once
// The controller's inside, shared by cell_controller.cpp (commands, states, events, journal
// bookkeeping, the run loop), scan_cycle.cpp (scan, batch, rescan, empty / nothing pickable),
// pick_sequence.cpp (pick, transfer, insert, resolving the journal's open step) and recovery.cpp.
// Not included outside core/cell.
#include <condition_variable>
#include <nlohmann/json.hpp>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "core/cell/cell_controller.h"
#include "core/cell/cell_geometry.h"
#include "core/cell/open_step.h"

namespace pelletcell::cell {

// Thrown from a step boundary when the operator asked to stop / shut down (never leaves run()).
struct StopRequested {};
struct ShutdownRequested {};

enum class Activity { none, cycle, home, scan_once, reset, go_idle };

// A scan's result as the pick sequence uses it.
struct PlannedScan {
  int index = 0;
  std::vector<Detection> detections;
  PickPlan plan;
  int points_above_floor = 0;
  // Not empty: the scan proves its batch is all the bin holds (empty_proof.h; picking.infer_empty),
  // the argument's figures.
  std::string empty_once_picked;
  // Not empty: the scan proves the pellets its batch leaves can never be picked and the batch will
  // not move them (empty_proof.h, only_unpickable_left), the argument's figures.
  std::string only_unpickable_left;
};

struct CellController::Impl {
  Impl(const CellConfig& config, CellDevices& devices, JournalStore& store, CellObserver& observer);

  // --- cell_controller.cpp: commands, states, events, journal ---
  std::string command(std::string_view name);
  void run();
  Activity wait_for_activity();
  void perform(Activity activity);
  void recover_inventory();
  void set_state(CellState to, const std::string& cause);
  void emit(const std::string& kind, nlohmann::json fields);
  void journal(JournalRecord record);
  void checkpoint();  // a step boundary: pause, stop, shutdown take effect here
  void enter_fault(const std::string& cause);
  void stop_safely(const std::string& cause);
  CellState state() const;
  std::optional<int> tube_with_room() const;

  // --- scan_cycle.cpp ---
  void run_cycle();
  PlannedScan scan_and_plan(int pass);  // pass 0: the normal scan (picking.scan_passes); else that pass alone
  PlannedScan scan_and_plan(const std::vector<int>& passes);  // the passes merged into one scan
  bool bin_looks_empty(const PlannedScan& scan) const;
  CellCounters inventory_counters() const;
  bool batch_went_cleanly(const PlannedScan& scan, int limit, const CellCounters& before) const;
  // --- pick_sequence.cpp ---
  void home();
  void resolve_open_step();
  // --- recovery.cpp: nothing pickable, beyond other views ---
  enum class RecoveryPick { none, picked, failed, no_tube };
  // Wall-blocked pellets picked with the cup turned on the mantle: one as nothing-pickable
  // recovery, or after a clean batch those of the same scan that no batch pick came near.
  RecoveryPick pick_turned(const PlannedScan& scan, bool after_batch);
  std::string unreachable_release(const Detection& det, const PickCandidate& pick) const;  // "": reachable
  // The part on the cup after the lift, or nothing (every attempt failed, or it dropped).
  std::optional<HeldPart> pick(const PlannedScan& scan, int detection);
  // lost_at_tube: released, but the mouth beam saw no pass (tube now marked jammed).
  enum class InsertOutcome { inserted, dropped, no_tube, lost_at_tube };
  InsertOutcome insert_held(const HeldPart& part, int pellet);
  bool release_over(int tube, int pellet);  // true: in the tube (or no mouth sensor to tell)
  std::string wait_for_mouth_pass(int tube, std::uint64_t passes_before);
  void record_lost_at_tube(int tube, int pellet, const std::string& why);
  void mark_tube_jammed(int tube, const std::string& cause);
  void retreat_along(const JournalRecord& pick_begin);
  void apply_tube_marks();
  void keep_vacuum_only_if_holding() noexcept;
  void move(const Eigen::Isometry3d& T_base_tcp, double speed_mm_s);
  void up_to_transfer_height();
  bool part_still_held();
  double transfer_speed() const;
  int inventory_scans() const;
  int tube_fill(int tube) const;
  void record_drop(int pellet, const std::string& where);

  const CellConfig config;
  CellDevices& devices;
  JournalStore& store;
  CellObserver& observer;
  std::unique_ptr<Detector> detector;
  DetectionParams detection_params;
  PickParams pick_params;

  // Shared with the operator thread: everything below mu.
  mutable std::mutex mu;
  std::condition_variable wake;
  CellStatus status;
  std::optional<Activity> requested;
  bool stop_requested = false, pause_requested = false, shutdown_requested = false;
  bool active = false;  // an activity was taken from `requested` and has not finished
  Activity interrupted_activity = Activity::none;  // what a fault cut short (reset resumes it)
  InventorySnapshot inventory;
  struct TubeMarkRequest { int tube; TubeMark mark; bool emptied; };
  std::vector<TubeMarkRequest> tube_mark_requests;

  // Controller thread only.
  std::uint64_t next_seq = 1;
  std::uint64_t next_event_seq = 1;
  int current_scan = -1;
  bool recovered = false;  // the inventory was derived from the store
};

}  // namespace pelletcell::cell
