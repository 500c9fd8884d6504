// The open step at the end of a journal (see open_step.h).
#include "core/cell/open_step.h"

namespace pelletcell::cell {

const char* to_string(OpenStep step) {
  switch (step) {
    case OpenStep::none: return "none";
    case OpenStep::picking: return "picking";
    case OpenStep::held: return "held";
    case OpenStep::inserting: return "inserting";
  }
  return "?";
}

JournalTail journal_tail(const std::vector<JournalRecord>& records) {
  JournalTail tail;
  for (const JournalRecord& r : records) {
    tail.last_seq = r.seq;
    switch (r.kind) {
      case RecordKind::scan:
        tail = JournalTail{OpenStep::none, {}, {}, -1, r.scan, r.seq};
        break;
      case RecordKind::pick_begin:
        tail.step = OpenStep::picking;
        tail.pick_begin = r;
        tail.picked.reset();
        tail.tube = -1;
        break;
      case RecordKind::picked:
        tail.step = OpenStep::held;
        tail.picked = r;
        break;
      case RecordKind::insert_begin:
        tail.step = OpenStep::inserting;
        tail.tube = r.tube;
        break;
      case RecordKind::pick_failed:
      case RecordKind::inserted:
      case RecordKind::dropped:
      case RecordKind::lost_at_tube:
        tail.step = OpenStep::none;
        tail.pick_begin.reset();
        tail.picked.reset();
        tail.tube = -1;
        break;
      case RecordKind::tube_mark: break;
    }
  }
  return tail;
}

}  // namespace pelletcell::cell
