#pragma once
// The sequencer of the cell: scan the bin, detect and plan, pick each pellet of the batch, put it
// into the next tube with room, rescan, until the bin is empty. A blocking run loop called on the
// daemon's controller thread; devices only through CellDevices, storage only through
// JournalStore, reports through CellObserver. Every state change has a cause; a fault goes to a
// safe state (motion stopped smoothly, vacuum kept on while a part is held) and waits for
// `reset`. No I/O, no threads of its own, no clock: time is CellDevices::now_ns().
// Behaviour, events and recovery rules: docs/cell-controller.md.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/cell/cell_devices.h"
#include "core/cell/journal.h"
#include "core/config/cell_config.h"
#include "core/detection/detector.h"
#include "core/picking/pick_planner.h"

namespace pelletcell::cell {

enum class CellState { idle, homing, scanning, detecting, picking, transfer, inserting,
                       nothing_pickable, paused, stopping, faulted, bin_empty,
                       tubes_full };  // every tube full or marked: the operator empties/clears one
const char* to_string(CellState state);

// CellCounters: core/cell/journal.h (they are derived from the journal).

struct CellStatus {
  CellState state = CellState::idle;
  std::string cause;
  CellCounters counters;
  std::vector<int> tube_fill;
  std::optional<int> held_detection;
  int batch_left = 0;
  std::string fault;
  std::int64_t since_ns = 0;
};

struct CellEvent {
  std::uint64_t seq = 0;
  std::int64_t t_ns = 0;
  std::string kind;  // state, scan, pick, insert, fault, drop, tube
  std::string json;  // one JSON object, includes "kind"
};

class CellObserver {
 public:
  virtual ~CellObserver() = default;
  virtual void on_event(const CellEvent&) = 0;  // state changes, picks, inserts, faults
  virtual void on_scan(int scan_index, const ScanData&, const std::vector<Detection>&, const PickPlan&) = 0;
};

struct TubeInfo {
  int fill = 0;
  int capacity = 0;
  TubeMark mark = TubeMark::ok;
};

class CellController {
 public:
  CellController(const CellConfig&, CellDevices&, JournalStore&, CellObserver&);
  ~CellController();
  CellController(const CellController&) = delete;
  CellController& operator=(const CellController&) = delete;

  void run();  // until shutdown(); recovers from the journal first
  // Thread-safe, from the operator thread. Returns "" when accepted, else why not (state names it).
  std::string command(std::string_view name);  // start pause resume stop home scan reset shutdown
  CellStatus status() const;

  // Additions (thread-safe as well).
  std::vector<TubeInfo> tubes() const;
  // The operator marks a tube full or jammed (skipped) or ok again after emptying/clearing it
  // (emptying sets its fill to 0). Returns "" when accepted, else why not.
  std::string mark_tube(int tube, TubeMark mark, bool emptied = false);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace pelletcell::cell
