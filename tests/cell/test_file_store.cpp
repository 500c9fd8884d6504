// The file store: records survive reopening, a torn last line is cut off with a warning, garbage
// is a clear error, the snapshot is replaced atomically (never a temp file left as the truth).
#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

#include "core/common/error.h"
#include "daemon/state/file_journal_store.h"

using namespace pelletcell;
using namespace pelletcell::cell;
using pelletcell::state::FileJournalStore;
namespace fs = std::filesystem;

namespace {

struct TempDir {
  fs::path path;
  TempDir() {
    path = fs::temp_directory_path() / ("pelletcell_store_" + std::to_string(::getpid()) + "_" + std::to_string(counter()++));
    fs::remove_all(path);
  }
  ~TempDir() { fs::remove_all(path); }
  static int& counter() {
    static int n = 0;
    return n;
  }
};

JournalRecord record(std::uint64_t seq, RecordKind kind, int tube = -1) {
  JournalRecord r;
  r.seq = seq;
  r.kind = kind;
  r.scan = 0;
  r.pellet = 1;
  r.tube = tube;
  return r;
}

std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

TEST_CASE("file store: records and the snapshot survive reopening", "[cell][store]") {
  TempDir dir;
  InventorySnapshot snapshot;
  snapshot.journal_seq = 2;
  snapshot.counters.inserted = 1;
  snapshot.tube_fill = {1, 0};
  snapshot.tube_marks = {TubeMark::ok, TubeMark::jammed};
  {
    FileJournalStore store((dir.path / "nested" / "state").string());  // creates the parents
    CHECK(store.load_records().empty());
    CHECK_FALSE(store.load_snapshot().has_value());
    store.append(record(1, RecordKind::insert_begin, 0));
    store.append(record(2, RecordKind::inserted, 0));
    store.save_snapshot(snapshot);
    CHECK(store.warnings().empty());
  }
  FileJournalStore again((dir.path / "nested" / "state").string());
  const auto records = again.load_records();
  REQUIRE(records.size() == 2);
  CHECK(records[1].kind == RecordKind::inserted);
  CHECK(records[1].tube == 0);
  const auto loaded = again.load_snapshot();
  REQUIRE(loaded.has_value());
  CHECK(to_json(*loaded) == to_json(snapshot));
  CHECK_FALSE(fs::exists(dir.path / "nested" / "state" / "inventory.json.tmp"));
  again.append(record(3, RecordKind::scan));
  const std::string on_disk = read_file(dir.path / "nested" / "state" / "journal.jsonl");
  CHECK(std::count(on_disk.begin(), on_disk.end(), '\n') == 3);  // on disk when append returned
}

TEST_CASE("file store: a torn last line is ignored with a warning and cut off", "[cell][store]") {
  TempDir dir;
  std::string full;
  {
    FileJournalStore store(dir.path.string());
    store.append(record(1, RecordKind::scan));
    store.append(record(2, RecordKind::pick_begin));
    full = read_file(dir.path / "journal.jsonl");
  }
  const std::size_t second = full.find('\n') + 1;
  // The crash tore the second record after 9 bytes.
  fs::resize_file(dir.path / "journal.jsonl", second + 9);
  {
    FileJournalStore store(dir.path.string());
    CHECK(store.load_records().size() == 1);
    REQUIRE(store.warnings().size() == 1);
    CHECK_THAT(store.warnings()[0], Catch::Contains("torn last line"));
    CHECK(fs::file_size(dir.path / "journal.jsonl") == second);  // cut, so the next append starts clean
    store.append(record(2, RecordKind::pick_failed));
  }
  FileJournalStore reopened(dir.path.string());
  CHECK(reopened.warnings().empty());
  REQUIRE(reopened.load_records().size() == 2);
  CHECK(reopened.load_records()[1].kind == RecordKind::pick_failed);
}

TEST_CASE("file store: garbage gives a clear error naming the file and line", "[cell][store]") {
  TempDir dir;
  fs::create_directories(dir.path);
  {
    std::ofstream out(dir.path / "journal.jsonl");
    out << to_json_line(record(1, RecordKind::scan)) << "\n" << "this is not json\n";
  }
  try {
    FileJournalStore store(dir.path.string());
    FAIL("accepted a garbage journal");
  } catch (const FileFormatError& e) {
    CHECK_THAT(e.what(), Catch::Contains("journal.jsonl") && Catch::Contains("line 2"));
  }
  {
    std::ofstream out(dir.path / "journal.jsonl", std::ios::trunc);
  }
  {
    std::ofstream out(dir.path / "inventory.json");
    out << "{\"journal_seq\": 1}";
  }
  FileJournalStore store(dir.path.string());
  CHECK_THROWS_WITH(store.load_snapshot(), Catch::Contains("inventory.json") && Catch::Contains("counters"));
}

TEST_CASE("file store: an unwritable state directory is an error, not a crash", "[cell][store]") {
  // A file where the directory should be refuses even for root.
  TempDir dir;
  fs::create_directories(dir.path);
  { std::ofstream(dir.path / "file") << "x"; }
  CHECK_THROWS_AS(FileJournalStore((dir.path / "file" / "state").string()), FileFormatError);
}

TEST_CASE("file store: a second store on the same state directory is refused while the first lives",
          "[cell][store]") {
  TempDir dir;
  {
    FileJournalStore first(dir.path.string());
    first.append(record(1, RecordKind::scan));
    try {
      FileJournalStore second(dir.path.string());
      FAIL("a second store opened a locked state directory");
    } catch (const FileFormatError& e) {
      CHECK_THAT(e.what(), Catch::Contains("in use"));
      CHECK_THAT(e.what(), Catch::Contains(dir.path.string()));
    }
    CHECK(first.load_records().size() == 1);  // the refused one changed nothing
  }
  FileJournalStore after(dir.path.string());  // the lock went with the first
  CHECK(after.load_records().size() == 1);
}
