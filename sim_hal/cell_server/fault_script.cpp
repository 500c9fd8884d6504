#include "sim_hal/cell_server/fault_script.h"

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <cmath>

#include "core/common/error.h"

namespace pelletcell::sim {
namespace {

constexpr WorldEventKind kEventKinds[] = {
    WorldEventKind::sealed, WorldEventKind::unsealed, WorldEventKind::picked, WorldEventKind::released,
    WorldEventKind::inserted, WorldEventKind::jammed, WorldEventKind::fell_back, WorldEventKind::lost,
    WorldEventKind::nudged, WorldEventKind::leak_started, WorldEventKind::slipped};
constexpr FaultKind kFaultKinds[] = {FaultKind::rsi_silence, FaultKind::modbus_down, FaultKind::leak,
                                     FaultKind::slip, FaultKind::scanner_gap};

// A day of simulated time is far more than any test runs; larger values are typos.
constexpr double kMaxSeconds = 86400;
constexpr double kMaxMs = 600000;
constexpr double kMaxProfiles = 1e6;

std::vector<std::string_view> words_of(std::string_view line) {
  std::vector<std::string_view> words;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
    const std::size_t start = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t' && line[i] != '\r') ++i;
    if (i > start) words.push_back(line.substr(start, i - start));
  }
  return words;
}

std::string list_of_events() {
  std::string out;
  for (WorldEventKind k : kEventKinds) out += (out.empty() ? "" : "|") + std::string(to_string(k));
  return out;
}

std::string list_of_faults() {
  std::string out;
  for (FaultKind k : kFaultKinds) out += (out.empty() ? "" : "|") + std::string(to_string(k));
  return out;
}

// Throws a bare message; the callers prefix the source and line.
double number(std::string_view word, const char* what, double lo, double hi) {
  double value = 0;
  const auto [ptr, ec] = std::from_chars(word.data(), word.data() + word.size(), value);
  if (ec != std::errc() || ptr != word.data() + word.size() || !std::isfinite(value)) {
    throw ConfigError(std::string(what) + " '" + std::string(word) + "' is not a number");
  }
  if (value < lo || value > hi) {
    throw ConfigError(std::string(what) + " " + std::string(word) + " is outside [" + std::to_string(lo) + ", " +
                      std::to_string(hi) + "]");
  }
  return value;
}

int whole_number(std::string_view word, const char* what, int lo, int hi) {
  int value = 0;
  const auto [ptr, ec] = std::from_chars(word.data(), word.data() + word.size(), value);
  if (ec != std::errc() || ptr != word.data() + word.size()) {
    throw ConfigError(std::string(what) + " '" + std::string(word) + "' is not a whole number");
  }
  if (value < lo || value > hi) {
    throw ConfigError(std::string(what) + " " + std::string(word) + " is outside [" + std::to_string(lo) + ", " +
                      std::to_string(hi) + "]");
  }
  return value;
}

WorldEventKind event_named(std::string_view word) {
  for (WorldEventKind k : kEventKinds)
    if (word == to_string(k)) return k;
  throw ConfigError("unknown event '" + std::string(word) + "' (expected " + list_of_events() + ")");
}

FaultKind fault_named(std::string_view word) {
  for (FaultKind k : kFaultKinds)
    if (word == to_string(k)) return k;
  throw ConfigError("unknown fault '" + std::string(word) + "' (expected " + list_of_faults() + ")");
}

// The FAULT [ARG] part; `words` starts at the fault name.
void read_fault(const std::vector<std::string_view>& words, std::size_t first, FaultSpec& out) {
  if (first >= words.size()) throw ConfigError("missing the fault (expected " + list_of_faults() + ")");
  out.kind = fault_named(words[first]);
  const std::size_t args = words.size() - first - 1;
  const bool needs_arg = out.kind == FaultKind::rsi_silence || out.kind == FaultKind::modbus_down ||
                         out.kind == FaultKind::scanner_gap;
  const std::size_t max_args = out.kind == FaultKind::slip ? 0 : 1;
  if (needs_arg && args == 0) throw ConfigError(std::string(to_string(out.kind)) + " needs a value");
  if (args > max_args) {
    throw ConfigError("unexpected '" + std::string(words[first + 1 + max_args]) + "' after " +
                      to_string(out.kind));
  }
  switch (out.kind) {
    case FaultKind::rsi_silence:
    case FaultKind::modbus_down:
      out.arg = number(words[first + 1], "milliseconds", 1, kMaxMs);
      break;
    case FaultKind::scanner_gap:
      out.arg = whole_number(words[first + 1], "profiles", 1, static_cast<int>(kMaxProfiles));
      break;
    case FaultKind::leak:
      out.arg = args == 1 ? number(words[first + 1], "residual mbar", 0, 2000) : kDefaultLeakResidualMbar;
      break;
    case FaultKind::slip:
      out.arg = 0;
      break;
  }
}

FaultSpec parse_words(const std::vector<std::string_view>& words) {
  FaultSpec out;
  if (words[0] == "at") {
    if (words.size() < 2) throw ConfigError("'at' needs SECONDS");
    out.trigger = FaultTrigger::at_time;
    out.at_s = number(words[1], "seconds", 0, kMaxSeconds);
    read_fault(words, 2, out);
  } else if (words[0] == "on") {
    if (words.size() < 3) throw ConfigError("'on' needs EVENT N");
    out.trigger = FaultTrigger::on_event;
    out.event = event_named(words[1]);
    out.event_count = whole_number(words[2], "event count", 1, 1000000);
    read_fault(words, 3, out);
  } else {
    throw ConfigError("a fault starts with 'at SECONDS' or 'on EVENT N', not '" + std::string(words[0]) + "'");
  }
  return out;
}

std::string_view without_comment(std::string_view line) {
  const auto hash = line.find('#');
  return hash == std::string_view::npos ? line : line.substr(0, hash);
}

}  // namespace

const char* to_string(FaultKind kind) {
  switch (kind) {
    case FaultKind::rsi_silence: return "rsi_silence";
    case FaultKind::modbus_down: return "modbus_down";
    case FaultKind::leak: return "leak";
    case FaultKind::slip: return "slip";
    case FaultKind::scanner_gap: return "scanner_gap";
  }
  return "unknown";
}

std::vector<FaultSpec> parse_fault_script(std::string_view text, const std::string& source) {
  std::vector<FaultSpec> faults;
  int line_number = 0;
  std::size_t start = 0;
  while (start < text.size()) {
    const std::size_t end = std::min(text.find('\n', start), text.size());
    ++line_number;
    const std::string_view line = text.substr(start, end - start);
    start = end + 1;
    if (line.find('\0') != std::string_view::npos) {
      throw ConfigError(source + ":" + std::to_string(line_number) + ": a NUL byte (not a text file)");
    }
    const auto words = words_of(without_comment(line));
    if (words.empty()) continue;
    try {
      FaultSpec fault = parse_words(words);
      fault.line = line_number;
      faults.push_back(fault);
    } catch (const ConfigError& e) {
      throw ConfigError(source + ":" + std::to_string(line_number) + ": " + e.what());
    }
  }
  return faults;
}

FaultSpec parse_fault_spec(std::string_view line, const std::string& source) {
  if (line.find('\n') != std::string_view::npos) throw ConfigError(source + ": one fault per --fault");
  const auto words = words_of(without_comment(line));
  if (words.empty()) throw ConfigError(source + ": empty fault");
  try {
    return parse_words(words);
  } catch (const ConfigError& e) {
    throw ConfigError(source + ": " + e.what());
  }
}

std::string describe(const FaultSpec& fault) {
  char when[96];
  if (fault.trigger == FaultTrigger::at_time) {
    std::snprintf(when, sizeof when, "at %g s", fault.at_s);
  } else {
    std::snprintf(when, sizeof when, "on %s #%d", to_string(fault.event), fault.event_count);
  }
  char what[96];
  switch (fault.kind) {
    case FaultKind::rsi_silence:
    case FaultKind::modbus_down: std::snprintf(what, sizeof what, "%s %g ms", to_string(fault.kind), fault.arg); break;
    case FaultKind::leak: std::snprintf(what, sizeof what, "leak to %g mbar", fault.arg); break;
    case FaultKind::slip: std::snprintf(what, sizeof what, "slip"); break;
    case FaultKind::scanner_gap: std::snprintf(what, sizeof what, "scanner_gap %g profiles", fault.arg); break;
  }
  return std::string(when) + ": " + what;
}

}  // namespace pelletcell::sim
