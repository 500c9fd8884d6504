#pragma once
// The journal and the inventory snapshot as files in the daemon's state directory:
//   journal.jsonl   one record per line, appended and fdatasync'd before append() returns
//   inventory.json  the snapshot: written to inventory.json.tmp, fsync'd, renamed over, the
//                   directory fsync'd, so a reader sees the old or the new one, never a mix
// Opening the store checks the journal: a torn last line (a crash mid-write) is cut off with a
// warning; any other malformed line throws FileFormatError naming the file and line.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/cell/journal.h"

namespace pelletcell::state {

class FileJournalStore : public cell::JournalStore {
 public:
  // Creates the directory (and parents) if missing and locks the journal for this store's
  // lifetime. Throws FileFormatError, also when another store (process) holds the lock.
  explicit FileJournalStore(std::string state_dir);
  ~FileJournalStore() override;
  FileJournalStore(const FileJournalStore&) = delete;
  FileJournalStore& operator=(const FileJournalStore&) = delete;

  void append(const cell::JournalRecord& record) override;
  std::vector<cell::JournalRecord> load_records() override;
  void save_snapshot(const cell::InventorySnapshot& snapshot) override;
  std::optional<cell::InventorySnapshot> load_snapshot() override;

  // What opening found and repaired (e.g. the torn last line), for the daemon's log.
  const std::vector<std::string>& warnings() const { return warnings_; }
  std::string journal_path() const;
  std::string snapshot_path() const;

 private:
  std::string dir_;
  int journal_fd_ = -1;
  std::vector<cell::JournalRecord> records_;  // what the file holds (kept in step with append)
  std::vector<std::string> warnings_;
};

}  // namespace pelletcell::state
