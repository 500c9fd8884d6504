// Journal records and snapshots: JSON round trips, refusals with named fields, replay arithmetic,
// the open step at the end of a journal, and whole-text parsing with a torn tail.
#include <catch2/catch.hpp>

#include "core/cell/journal.h"
#include "core/cell/open_step.h"
#include "core/common/error.h"

using namespace pelletcell;
using namespace pelletcell::cell;

namespace {

JournalRecord make(std::uint64_t seq, RecordKind kind, int tube = -1) {
  JournalRecord r;
  r.seq = seq;
  r.t_ns = static_cast<std::int64_t>(seq) * 1000;
  r.kind = kind;
  r.scan = 0;
  r.pellet = 3;
  r.tube = tube;
  if (kind == RecordKind::pick_begin) {
    r.attempt = 2;
    r.point_mm = {500.25, -3.5, 112.125};
    r.approach = Eigen::Vector3d(0, 0.6, 0.8);
    r.pellet_center_mm = {500, -3, 106};
    r.pellet_axis = Eigen::Vector3d(1, 0, 0);
  }
  if (kind == RecordKind::pick_failed) r.why = "no vacuum";
  if (kind == RecordKind::dropped) r.why = "transfer";
  if (kind == RecordKind::tube_mark) r.why = "jammed";
  if (kind == RecordKind::scan) {
    r.points = 1234;
    r.detections = 9;
    r.pickable = 7;
    r.batch = 5;
    r.compute_ms = 12.5;
  }
  return r;
}

}  // namespace

TEST_CASE("every record kind survives its JSON line", "[cell][journal]") {
  for (RecordKind kind : {RecordKind::scan, RecordKind::pick_begin, RecordKind::picked, RecordKind::pick_failed,
                          RecordKind::insert_begin, RecordKind::inserted, RecordKind::dropped, RecordKind::tube_mark}) {
    const int tube = kind == RecordKind::insert_begin || kind == RecordKind::inserted || kind == RecordKind::tube_mark ? 4 : -1;
    const JournalRecord r = make(7, kind, tube);
    const std::string line = to_json_line(r);
    INFO(line);
    CHECK(line.find('\n') == std::string::npos);
    const JournalRecord back = parse_journal_line(line);
    CHECK(back.seq == 7);
    CHECK(back.kind == kind);
    CHECK(back.t_ns == 7000);
    CHECK(back.why == r.why);
    if (tube >= 0) CHECK(back.tube == 4);
    if (kind == RecordKind::pick_begin) {
      CHECK(back.attempt == 2);
      CHECK(back.point_mm == r.point_mm);
      CHECK(back.approach.isApprox(r.approach));
    }
    if (kind == RecordKind::scan) {
      CHECK(back.batch == 5);
      CHECK(back.compute_ms == 12.5);
    }
  }
}

TEST_CASE("malformed records are refused with the reason", "[cell][journal]") {
  const auto refuses = [](const std::string& line, const std::string& needle) {
    INFO(line);
    try {
      parse_journal_line(line);
      FAIL("accepted");
    } catch (const FileFormatError& e) {
      CHECK_THAT(e.what(), Catch::Contains(needle));
    }
  };
  refuses("", "not valid JSON");
  refuses("[1,2]", "not a JSON object");
  refuses(R"({"seq":1,"t_ns":0,"kind":"teleported","scan":0})", "unknown kind");
  refuses(R"({"seq":0,"t_ns":0,"kind":"picked","scan":0})", "seq must be >= 1");
  refuses(R"({"seq":1,"t_ns":0,"kind":"inserted","scan":0,"pellet":1})", "missing \"tube\"");
  refuses(R"({"seq":1,"t_ns":0,"kind":"inserted","scan":0,"pellet":1,"tube":"two"})", "\"tube\" has the wrong type");
  refuses(R"({"seq":1,"t_ns":0,"kind":"pick_begin","scan":0,"pellet":1,"attempt":1,"point":[1,2],"approach":[0,0,1],"pellet_center":[0,0,0],"pellet_axis":[0,0,1]})",
          "needs 3 finite numbers");
  refuses(R"({"seq":1,"t_ns":0,"kind":"pick_begin","scan":0,"pellet":1,"attempt":1,"point":[1,2,3],"approach":[0,0,2],"pellet_center":[0,0,0],"pellet_axis":[0,0,1]})",
          "not a unit vector");
  refuses(R"({"seq":1,"t_ns":0,"kind":"tube_mark","scan":0,"tube":1,"mark":"melted"})", "unknown tube mark");
}

TEST_CASE("replay derives counters and tube fill from the records", "[cell][journal]") {
  std::vector<JournalRecord> records = {
      make(1, RecordKind::scan),          make(2, RecordKind::pick_begin),    make(3, RecordKind::pick_failed),
      make(4, RecordKind::pick_begin),    make(5, RecordKind::picked),        make(6, RecordKind::insert_begin, 1),
      make(7, RecordKind::inserted, 1),   make(8, RecordKind::pick_begin),    make(9, RecordKind::picked),
      make(10, RecordKind::dropped),      make(11, RecordKind::tube_mark, 2), make(12, RecordKind::inserted, 1)};
  const InventorySnapshot s = replay({}, records, 3);
  CHECK(s.journal_seq == 12);
  CHECK(s.counters.scans == 1);
  CHECK(s.counters.compute_ms_total == 12.5);
  CHECK(s.counters.picks_attempted == 3);
  CHECK(s.counters.failed_picks == 1);
  CHECK(s.counters.picks_ok == 2);
  CHECK(s.counters.dropped == 1);
  CHECK(s.counters.inserted == 2);
  CHECK(s.tube_fill == std::vector<int>{0, 2, 0});
  CHECK(s.tube_marks[2] == TubeMark::jammed);

  SECTION("a snapshot plus the records after it gives the same inventory") {
    const InventorySnapshot half = replay({}, {records.begin(), records.begin() + 6}, 3);
    const InventorySnapshot rest = replay(half, records, 3);
    CHECK(to_json(rest) == to_json(s));
    CHECK(to_json(parse_inventory_snapshot(to_json(rest))) == to_json(s));
  }
  SECTION("emptying a tube sets its fill to 0 and clears its mark") {
    JournalRecord emptied = make(13, RecordKind::tube_mark, 1);
    emptied.why = "emptied";
    records.push_back(emptied);
    CHECK(replay({}, records, 3).tube_fill == std::vector<int>{0, 0, 0});
  }
}

TEST_CASE("inventory snapshots refuse inconsistent content", "[cell][journal]") {
  CHECK_THROWS_WITH(parse_inventory_snapshot("{}"), Catch::Contains("journal_seq"));
  CHECK_THROWS_WITH(parse_inventory_snapshot("garbage"), Catch::Contains("not valid JSON"));
  const std::string counters = R"("counters":{"scans":1,"picks_attempted":1,"picks_ok":1,"failed_picks":0,"inserted":1,"dropped":0})";
  CHECK_THROWS_WITH(parse_inventory_snapshot(R"({"journal_seq":3,)" + counters + R"(,"tube_fill":[1,2],"tube_marks":["ok"]})"),
                    Catch::Contains("differ in length"));
  CHECK_THROWS_WITH(parse_inventory_snapshot(R"({"journal_seq":3,)" + counters + R"(,"tube_fill":[-1],"tube_marks":["ok"]})"),
                    Catch::Contains("negative"));
  CHECK(parse_inventory_snapshot(R"({"journal_seq":3,)" + counters + R"(,"tube_fill":[1],"tube_marks":["full"]})")
            .tube_marks[0] == TubeMark::full);
}

TEST_CASE("the open step at the end of a journal", "[cell][journal]") {
  std::vector<JournalRecord> r = {make(1, RecordKind::scan)};
  CHECK(journal_tail(r).step == OpenStep::none);
  CHECK(journal_tail(r).last_scan == 0);
  r.push_back(make(2, RecordKind::pick_begin));
  CHECK(journal_tail(r).step == OpenStep::picking);
  CHECK(journal_tail(r).pick_begin->point_mm.x() == 500.25);
  r.push_back(make(3, RecordKind::picked));
  CHECK(journal_tail(r).step == OpenStep::held);
  r.push_back(make(4, RecordKind::tube_mark, 0));  // operator marks do not close a step
  CHECK(journal_tail(r).step == OpenStep::held);
  r.push_back(make(5, RecordKind::insert_begin, 2));
  CHECK(journal_tail(r).step == OpenStep::inserting);
  CHECK(journal_tail(r).tube == 2);
  CHECK(journal_tail(r).picked.has_value());
  r.push_back(make(6, RecordKind::inserted, 2));
  CHECK(journal_tail(r).step == OpenStep::none);
  CHECK_FALSE(journal_tail(r).pick_begin.has_value());
}

TEST_CASE("journal text: a torn last line is not a record, garbage is an error", "[cell][journal]") {
  const std::string a = to_json_line(make(1, RecordKind::scan)) + "\n";
  const std::string b = to_json_line(make(2, RecordKind::pick_begin)) + "\n";
  const ParsedJournal whole = parse_journal_text(a + b);
  CHECK(whole.records.size() == 2);
  CHECK_FALSE(whole.torn_tail);
  CHECK(whole.valid_bytes == a.size() + b.size());
  for (std::size_t cut = 1; cut < b.size(); ++cut) {  // a crash mid-write at every byte
    const ParsedJournal torn = parse_journal_text(a + b.substr(0, cut));
    INFO("cut " << cut);
    CHECK(torn.records.size() == 1);
    CHECK(torn.torn_tail);
    CHECK(torn.valid_bytes == a.size());
  }
  CHECK_THROWS_WITH(parse_journal_text(a + "hello\n" + b), Catch::Contains("journal line 2"));
  CHECK_THROWS_WITH(parse_journal_text("\x7f" "ELF binary"), Catch::Contains("journal line 1: not a record"));
  CHECK_THROWS_WITH(parse_journal_text(b + a), Catch::Contains("does not follow"));
}
