#pragma once
// The pick journal and the tube inventory. Every step of the pick sequence is appended as one
// record (one JSON line in the file store) and made durable before the robot acts on it; the
// counters and the tube fill are derived from the records, so a restart resumes exactly where
// the cell was (docs/cell-controller.md: recovery rules). A snapshot of the derived inventory is
// written atomically now and then; records after its journal_seq are replayed on top of it.
// The JournalStore interface is the only storage the controller sees; daemon/state has the file
// implementation, MemoryJournalStore serves tests.
#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace pelletcell::cell {

enum class RecordKind {
  scan,          // a scan was taken and planned (scan, points, detections, pickable, batch, compute_ms)
  pick_begin,    // about to descend on detection `pellet` of `scan`, attempt n, at point_mm
  picked,        // vacuum ok after the descent: the part is on the cup
  pick_failed,   // no vacuum (why); the cup is off again
  insert_begin,  // about to go over `tube` and release there
  inserted,      // released over `tube` and the part left the cup
  dropped,       // the part was lost while held (where: "lift", "transfer", "restart", ...)
  tube_mark,     // `tube` marked (mark: "ok", "full", "jammed", "emptied"; why: by whom / the cause)
  lost_at_tube,  // released over `tube`, left the cup, but the mouth beam saw no pass (why)
};
const char* to_string(RecordKind kind);

struct JournalRecord {
  std::uint64_t seq = 0;         // 1, 2, 3 ... assigned by the controller
  std::int64_t t_ns = 0;         // CellDevices::now_ns() when written
  RecordKind kind = RecordKind::scan;
  int scan = -1;                 // index of the scan the record belongs to (0-based)
  int pellet = -1;               // detection index within that scan
  int attempt = 0;               // pick_begin: 1 .. max_attempts
  Eigen::Vector3d point_mm = Eigen::Vector3d::Zero();  // pick_begin: pick point, base frame
  Eigen::Vector3d approach = Eigen::Vector3d::UnitZ();  // pick_begin: outward face normal
  // pick_begin: the detected pellet (base frame); picked: the same pellet in cup TCP coordinates,
  // so a held part can be inserted upright after a restart without its scan.
  Eigen::Vector3d pellet_center_mm = Eigen::Vector3d::Zero();
  Eigen::Vector3d pellet_axis = Eigen::Vector3d::UnitZ();
  int tube = -1;                 // insert_begin, inserted, tube_mark
  std::string why;               // pick_failed: reason; dropped: where; tube_mark: the mark; lost_at_tube: cause
  std::string cause;             // tube_mark: why it was set ("" = the operator)
  // scan records only
  int points = 0, detections = 0, pickable = 0, batch = 0;
  double compute_ms = 0;
};

// One JSON object, no newline. Pure functions: the file store calls them, fuzzers can too.
std::string to_json_line(const JournalRecord& record);
// Throws FileFormatError for anything that is not a complete, valid record (names the problem).
JournalRecord parse_journal_line(std::string_view line);

// A whole journal text (one record per line). A last line without its newline is a write torn
// by a crash: it is not a record (torn_tail, valid_bytes ends before it) if it looks like the
// start of one; anything else that does not parse throws FileFormatError naming the line.
struct ParsedJournal {
  std::vector<JournalRecord> records;
  std::size_t valid_bytes = 0;  // through the last complete line
  bool torn_tail = false;
};
ParsedJournal parse_journal_text(std::string_view text);

struct CellCounters {
  int scans = 0, picks_attempted = 0, picks_ok = 0, failed_picks = 0, inserted = 0, dropped = 0;
  int lost_at_tube = 0;  // released over a tube that did not take it (the tube is marked jammed)
  double compute_ms_total = 0;
};

enum class TubeMark { ok, full, jammed };
const char* to_string(TubeMark mark);

// The inventory derived from records 1 .. journal_seq.
struct InventorySnapshot {
  std::uint64_t journal_seq = 0;
  CellCounters counters;
  std::vector<int> tube_fill;          // pellets per tube
  std::vector<TubeMark> tube_marks;    // per tube; a marked tube is skipped
};
std::string to_json(const InventorySnapshot& snapshot);
InventorySnapshot parse_inventory_snapshot(std::string_view text);  // throws FileFormatError

// Storage for the journal and the snapshot. Implementations throw pelletcell::Error when they
// cannot store (the controller treats that as a fault: it never acts on an unrecorded step).
class JournalStore {
 public:
  virtual ~JournalStore() = default;
  virtual void append(const JournalRecord& record) = 0;       // durable when it returns
  virtual std::vector<JournalRecord> load_records() = 0;      // every durable record, in order
  virtual void save_snapshot(const InventorySnapshot& snapshot) = 0;  // atomic: old or new, never torn
  virtual std::optional<InventorySnapshot> load_snapshot() = 0;
};

// In memory (tests, dry runs). crash_after: append() throws JournalCrash once that many records
// are stored, as if the process died right there (the record is not stored).
struct JournalCrash {};
class MemoryJournalStore : public JournalStore {
 public:
  void append(const JournalRecord& record) override;
  std::vector<JournalRecord> load_records() override { return records_; }
  void save_snapshot(const InventorySnapshot& snapshot) override { snapshot_ = snapshot; }
  std::optional<InventorySnapshot> load_snapshot() override { return snapshot_; }

  std::optional<std::size_t> crash_after;
  std::vector<JournalRecord> records_;
  std::optional<InventorySnapshot> snapshot_;
};

// Replays records (those with seq > base.journal_seq) onto `base`; tube vectors are sized to
// tube_count. Pure: the controller's recovery and the tests use the same arithmetic.
InventorySnapshot replay(const InventorySnapshot& base, const std::vector<JournalRecord>& records,
                         int tube_count);

}  // namespace pelletcell::cell
