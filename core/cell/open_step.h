#pragma once
// What the journal says was under way when it ends: the step a restart (or a reset, or a start
// after a stop) must resolve with the gripper's reading before the cycle goes on.
#include <cstdint>
#include <optional>
#include <vector>

#include "core/cell/journal.h"

namespace pelletcell::cell {

enum class OpenStep {
  none,       // nothing held, nothing half done
  picking,    // pick_begin without outcome: the cup may be on a part in the pile
  held,       // picked without insert_begin: a part should be on the cup
  inserting,  // insert_begin without inserted: the part is on the cup over `tube`, or released
};
const char* to_string(OpenStep step);

struct JournalTail {
  OpenStep step = OpenStep::none;
  std::optional<JournalRecord> pick_begin;  // of the open step (picking, held, inserting)
  std::optional<JournalRecord> picked;      // held, inserting: the held geometry
  int tube = -1;                            // inserting
  int last_scan = -1;                       // index of the last scan record, -1: none
  std::uint64_t last_seq = 0;
};

JournalTail journal_tail(const std::vector<JournalRecord>& records);

}  // namespace pelletcell::cell
