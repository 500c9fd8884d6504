// Journal records and inventory snapshots as JSON, and the replay that derives the inventory.
#include "core/cell/journal.h"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "core/common/error.h"

namespace pelletcell::cell {
namespace {

using nlohmann::json;

constexpr RecordKind kAllKinds[] = {RecordKind::scan,         RecordKind::pick_begin, RecordKind::picked,
                                    RecordKind::pick_failed,  RecordKind::insert_begin,
                                    RecordKind::inserted,     RecordKind::dropped,    RecordKind::tube_mark,
                                    RecordKind::lost_at_tube};
constexpr TubeMark kAllMarks[] = {TubeMark::ok, TubeMark::full, TubeMark::jammed};

RecordKind kind_from(const std::string& name) {
  for (RecordKind kind : kAllKinds) {
    if (name == to_string(kind)) return kind;
  }
  throw FileFormatError("journal record: unknown kind \"" + name + "\"");
}

TubeMark mark_from(const std::string& name) {
  for (TubeMark mark : kAllMarks) {
    if (name == to_string(mark)) return mark;
  }
  throw FileFormatError("unknown tube mark \"" + name + "\"");
}

// Typed field access with a message that names the field, instead of nlohmann's generic one.
template <typename T>
T field(const json& object, const char* key, const char* what) {
  auto it = object.find(key);
  if (it == object.end()) throw FileFormatError(std::string(what) + ": missing \"" + key + "\"");
  try {
    return it->get<T>();
  } catch (const json::exception&) {
    throw FileFormatError(std::string(what) + ": \"" + key + "\" has the wrong type");
  }
}

template <typename T>
T optional_field(const json& object, const char* key, T fallback, const char* what) {
  if (!object.contains(key)) return fallback;
  return field<T>(object, key, what);
}

json parse_object(std::string_view text, const char* what) {
  json parsed = json::parse(text.begin(), text.end(), nullptr, /*allow_exceptions=*/false);
  if (parsed.is_discarded()) throw FileFormatError(std::string(what) + ": not valid JSON");
  if (!parsed.is_object()) throw FileFormatError(std::string(what) + ": not a JSON object");
  return parsed;
}

nlohmann::ordered_json vec(const Eigen::Vector3d& v) { return nlohmann::ordered_json::array({v.x(), v.y(), v.z()}); }

Eigen::Vector3d vector_field(const json& object, const char* key) {
  const auto v = field<std::vector<double>>(object, key, "journal record");
  if (v.size() != 3 || !std::isfinite(v[0]) || !std::isfinite(v[1]) || !std::isfinite(v[2])) {
    throw FileFormatError(std::string("journal record: \"") + key + "\" needs 3 finite numbers");
  }
  return {v[0], v[1], v[2]};
}

Eigen::Vector3d unit_field(const json& object, const char* key) {
  const Eigen::Vector3d v = vector_field(object, key);
  if (std::abs(v.norm() - 1) > 1e-6) throw FileFormatError(std::string("journal record: \"") + key + "\" is not a unit vector");
  return v;
}

}  // namespace

const char* to_string(RecordKind kind) {
  switch (kind) {
    case RecordKind::scan: return "scan";
    case RecordKind::pick_begin: return "pick_begin";
    case RecordKind::picked: return "picked";
    case RecordKind::pick_failed: return "pick_failed";
    case RecordKind::insert_begin: return "insert_begin";
    case RecordKind::inserted: return "inserted";
    case RecordKind::dropped: return "dropped";
    case RecordKind::tube_mark: return "tube_mark";
    case RecordKind::lost_at_tube: return "lost_at_tube";
  }
  return "?";
}

const char* to_string(TubeMark mark) {
  switch (mark) {
    case TubeMark::ok: return "ok";
    case TubeMark::full: return "full";
    case TubeMark::jammed: return "jammed";
  }
  return "?";
}

std::string to_json_line(const JournalRecord& r) {
  // Ordered: "seq" first, so a torn last line is recognisable as the start of a record.
  nlohmann::ordered_json j = {{"seq", r.seq}, {"t_ns", r.t_ns}, {"kind", to_string(r.kind)}, {"scan", r.scan}};
  switch (r.kind) {
    case RecordKind::scan:
      j["points"] = r.points;
      j["detections"] = r.detections;
      j["pickable"] = r.pickable;
      j["batch"] = r.batch;
      j["compute_ms"] = r.compute_ms;
      break;
    case RecordKind::pick_begin:
      j["pellet"] = r.pellet;
      j["attempt"] = r.attempt;
      j["point"] = vec(r.point_mm);
      j["approach"] = vec(r.approach);
      j["pellet_center"] = vec(r.pellet_center_mm);
      j["pellet_axis"] = vec(r.pellet_axis);
      break;
    case RecordKind::picked:
      j["pellet"] = r.pellet;
      j["pellet_center"] = vec(r.pellet_center_mm);
      j["pellet_axis"] = vec(r.pellet_axis);
      break;
    case RecordKind::pick_failed:
      j["pellet"] = r.pellet;
      j["why"] = r.why;
      break;
    case RecordKind::insert_begin:
    case RecordKind::inserted:
      j["pellet"] = r.pellet;
      j["tube"] = r.tube;
      break;
    case RecordKind::dropped:
      j["pellet"] = r.pellet;
      j["where"] = r.why;
      break;
    case RecordKind::tube_mark:
      j["tube"] = r.tube;
      j["mark"] = r.why;
      if (!r.cause.empty()) j["cause"] = r.cause;
      break;
    case RecordKind::lost_at_tube:
      j["pellet"] = r.pellet;
      j["tube"] = r.tube;
      j["why"] = r.why;
      break;
  }
  return j.dump();
}

JournalRecord parse_journal_line(std::string_view line) {
  constexpr const char* what = "journal record";
  const json j = parse_object(line, what);
  JournalRecord r;
  r.seq = field<std::uint64_t>(j, "seq", what);
  if (r.seq == 0) throw FileFormatError("journal record: seq must be >= 1");
  r.t_ns = field<std::int64_t>(j, "t_ns", what);
  r.kind = kind_from(field<std::string>(j, "kind", what));
  r.scan = field<int>(j, "scan", what);
  switch (r.kind) {
    case RecordKind::scan:
      r.points = field<int>(j, "points", what);
      r.detections = field<int>(j, "detections", what);
      r.pickable = field<int>(j, "pickable", what);
      r.batch = field<int>(j, "batch", what);
      r.compute_ms = field<double>(j, "compute_ms", what);
      if (!std::isfinite(r.compute_ms) || r.compute_ms < 0) throw FileFormatError("journal record: bad compute_ms");
      break;
    case RecordKind::pick_begin:
      r.pellet = field<int>(j, "pellet", what);
      r.attempt = field<int>(j, "attempt", what);
      if (r.attempt < 1) throw FileFormatError("journal record: attempt must be >= 1");
      r.point_mm = vector_field(j, "point");
      r.approach = unit_field(j, "approach");
      r.pellet_center_mm = vector_field(j, "pellet_center");
      r.pellet_axis = unit_field(j, "pellet_axis");
      break;
    case RecordKind::picked:
      r.pellet = field<int>(j, "pellet", what);
      r.pellet_center_mm = vector_field(j, "pellet_center");
      r.pellet_axis = unit_field(j, "pellet_axis");
      break;
    case RecordKind::pick_failed:
      r.pellet = field<int>(j, "pellet", what);
      r.why = field<std::string>(j, "why", what);
      break;
    case RecordKind::insert_begin:
    case RecordKind::inserted:
      r.pellet = field<int>(j, "pellet", what);
      r.tube = field<int>(j, "tube", what);
      if (r.tube < 0) throw FileFormatError("journal record: negative tube");
      break;
    case RecordKind::dropped:
      r.pellet = field<int>(j, "pellet", what);
      r.why = field<std::string>(j, "where", what);
      break;
    case RecordKind::tube_mark:
      r.tube = field<int>(j, "tube", what);
      if (r.tube < 0) throw FileFormatError("journal record: negative tube");
      r.why = field<std::string>(j, "mark", what);
      if (r.why != "emptied") mark_from(r.why);  // validates
      r.cause = optional_field<std::string>(j, "cause", "", what);
      break;
    case RecordKind::lost_at_tube:
      r.pellet = field<int>(j, "pellet", what);
      r.tube = field<int>(j, "tube", what);
      if (r.tube < 0) throw FileFormatError("journal record: negative tube");
      r.why = field<std::string>(j, "why", what);
      break;
  }
  return r;
}

std::string to_json(const InventorySnapshot& s) {
  json marks = json::array();
  for (TubeMark mark : s.tube_marks) marks.push_back(to_string(mark));
  const CellCounters& c = s.counters;
  json j = {{"journal_seq", s.journal_seq},
            {"counters",
             {{"scans", c.scans},
              {"picks_attempted", c.picks_attempted},
              {"picks_ok", c.picks_ok},
              {"failed_picks", c.failed_picks},
              {"inserted", c.inserted},
              {"dropped", c.dropped},
              {"lost_at_tube", c.lost_at_tube},
              {"compute_ms_total", c.compute_ms_total}}},
            {"tube_fill", s.tube_fill},
            {"tube_marks", marks}};
  return j.dump(1);
}

InventorySnapshot parse_inventory_snapshot(std::string_view text) {
  constexpr const char* what = "inventory snapshot";
  const json j = parse_object(text, what);
  InventorySnapshot s;
  s.journal_seq = field<std::uint64_t>(j, "journal_seq", what);
  const json counters = field<json>(j, "counters", what);
  if (!counters.is_object()) throw FileFormatError("inventory snapshot: \"counters\" is not an object");
  CellCounters& c = s.counters;
  c.scans = field<int>(counters, "scans", what);
  c.picks_attempted = field<int>(counters, "picks_attempted", what);
  c.picks_ok = field<int>(counters, "picks_ok", what);
  c.failed_picks = field<int>(counters, "failed_picks", what);
  c.inserted = field<int>(counters, "inserted", what);
  c.dropped = field<int>(counters, "dropped", what);
  c.lost_at_tube = optional_field<int>(counters, "lost_at_tube", 0, what);  // absent before the mouth sensors
  c.compute_ms_total = optional_field<double>(counters, "compute_ms_total", 0.0, what);
  s.tube_fill = field<std::vector<int>>(j, "tube_fill", what);
  for (const std::string& mark : field<std::vector<std::string>>(j, "tube_marks", what)) {
    s.tube_marks.push_back(mark_from(mark));
  }
  if (s.tube_marks.size() != s.tube_fill.size()) {
    throw FileFormatError("inventory snapshot: tube_fill and tube_marks differ in length");
  }
  for (int fill : s.tube_fill) {
    if (fill < 0) throw FileFormatError("inventory snapshot: negative tube fill");
  }
  return s;
}

ParsedJournal parse_journal_text(std::string_view text) {
  ParsedJournal out;
  std::size_t line_start = 0;
  int line_number = 0;
  while (line_start < text.size()) {
    ++line_number;
    const std::size_t end = text.find('\n', line_start);
    const std::string_view line = text.substr(line_start, end == std::string_view::npos ? text.npos : end - line_start);
    if (end == std::string_view::npos) {
      // A write cut short by a crash leaves a prefix of a record: the start of `{"seq":`.
      constexpr std::string_view kStart = R"({"seq":)";
      if (line.substr(0, kStart.size()) != kStart.substr(0, std::min(kStart.size(), line.size()))) {
        throw FileFormatError("journal line " + std::to_string(line_number) + ": not a record (no newline, not a torn record)");
      }
      out.torn_tail = true;
      break;
    }
    if (!line.empty()) {
      try {
        out.records.push_back(parse_journal_line(line));
      } catch (const FileFormatError& e) {
        throw FileFormatError("journal line " + std::to_string(line_number) + ": " + e.what());
      }
      if (out.records.size() > 1 && out.records.back().seq <= out.records[out.records.size() - 2].seq) {
        throw FileFormatError("journal line " + std::to_string(line_number) + ": seq " +
                              std::to_string(out.records.back().seq) + " does not follow " +
                              std::to_string(out.records[out.records.size() - 2].seq));
      }
    }
    line_start = end + 1;
    out.valid_bytes = line_start;
  }
  return out;
}

void MemoryJournalStore::append(const JournalRecord& record) {
  if (crash_after && records_.size() >= *crash_after) throw JournalCrash{};
  records_.push_back(record);
}

InventorySnapshot replay(const InventorySnapshot& base, const std::vector<JournalRecord>& records,
                         int tube_count) {
  InventorySnapshot s = base;
  const auto tubes = static_cast<std::size_t>(tube_count < 0 ? 0 : tube_count);
  s.tube_fill.resize(tubes, 0);
  s.tube_marks.resize(tubes, TubeMark::ok);
  const auto tube_ok = [&](int tube) { return tube >= 0 && static_cast<std::size_t>(tube) < tubes; };
  CellCounters& c = s.counters;
  for (const JournalRecord& r : records) {
    if (r.seq <= base.journal_seq) continue;
    s.journal_seq = r.seq;
    switch (r.kind) {
      case RecordKind::scan:
        ++c.scans;
        c.compute_ms_total += r.compute_ms;
        break;
      case RecordKind::pick_begin: ++c.picks_attempted; break;
      case RecordKind::picked: ++c.picks_ok; break;
      case RecordKind::pick_failed: ++c.failed_picks; break;
      case RecordKind::insert_begin: break;
      case RecordKind::inserted:
        ++c.inserted;
        if (tube_ok(r.tube)) ++s.tube_fill[static_cast<std::size_t>(r.tube)];
        break;
      case RecordKind::dropped: ++c.dropped; break;
      case RecordKind::lost_at_tube: ++c.lost_at_tube; break;
      case RecordKind::tube_mark:
        if (!tube_ok(r.tube)) break;
        if (r.why == "emptied") {
          s.tube_fill[static_cast<std::size_t>(r.tube)] = 0;
          s.tube_marks[static_cast<std::size_t>(r.tube)] = TubeMark::ok;
        } else {
          s.tube_marks[static_cast<std::size_t>(r.tube)] = mark_from(r.why);
        }
        break;
    }
  }
  return s;
}

}  // namespace pelletcell::cell
