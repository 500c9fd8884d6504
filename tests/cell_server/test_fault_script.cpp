#include <catch2/catch.hpp>
#include <string>

#include "core/common/error.h"
#include "sim_hal/cell_server/fault_script.h"

using namespace pelletcell;
using namespace pelletcell::sim;

namespace {

std::string error_of(const std::string& text) {
  try {
    parse_fault_script(text, "f.txt");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("fault script: every fault kind, both triggers, comments and blank lines", "[cell_server][faults]") {
  const std::string text =
      "# a comment line\n"
      "\n"
      "at 1.5 rsi_silence 200   # trailing comment\n"
      "  at 0 modbus_down 300\n"
      "on sealed 2 leak\n"
      "on picked 1 leak 50\n"
      "on inserted 3 slip\r\n"
      "at 10 scanner_gap 25\n";
  const auto faults = parse_fault_script(text, "f.txt");
  REQUIRE(faults.size() == 6);
  CHECK(faults[0].trigger == FaultTrigger::at_time);
  CHECK(faults[0].at_s == 1.5);
  CHECK(faults[0].kind == FaultKind::rsi_silence);
  CHECK(faults[0].arg == 200);
  CHECK(faults[0].line == 3);
  CHECK(faults[1].kind == FaultKind::modbus_down);
  CHECK(faults[1].at_s == 0);
  CHECK(faults[1].line == 4);
  CHECK(faults[2].trigger == FaultTrigger::on_event);
  CHECK(faults[2].event == WorldEventKind::sealed);
  CHECK(faults[2].event_count == 2);
  CHECK(faults[2].kind == FaultKind::leak);
  CHECK(faults[2].arg == kDefaultLeakResidualMbar);
  CHECK(faults[3].arg == 50);
  CHECK(faults[3].event == WorldEventKind::picked);
  CHECK(faults[4].kind == FaultKind::slip);
  CHECK(faults[4].event == WorldEventKind::inserted);
  CHECK(faults[4].line == 7);
  CHECK(faults[5].kind == FaultKind::scanner_gap);
  CHECK(faults[5].arg == 25);
  CHECK(describe(faults[0]) == "at 1.5 s: rsi_silence 200 ms");
  CHECK(describe(faults[2]) == "on sealed #2: leak to 100 mbar");
  CHECK(parse_fault_script("", "f").empty());
  CHECK(parse_fault_script("# nothing\n   \n", "f").empty());
}

TEST_CASE("fault script: errors name the source, the line and the reason", "[cell_server][faults]") {
  CHECK(error_of("at 1 slip\nat x slip\n") == "f.txt:2: seconds 'x' is not a number");
  CHECK(error_of("\n\nat 1 explode\n").rfind("f.txt:3: unknown fault 'explode'", 0) == 0);
  CHECK(error_of("on teleported 1 slip").rfind("f.txt:1: unknown event 'teleported'", 0) == 0);
  CHECK(error_of("on sealed 0 slip") .rfind("f.txt:1: event count 0 is outside", 0) == 0);
  CHECK(error_of("on sealed 1.5 slip") == "f.txt:1: event count '1.5' is not a whole number");
  CHECK(error_of("at 1 rsi_silence") == "f.txt:1: rsi_silence needs a value");
  CHECK(error_of("at 1 modbus_down 0").rfind("f.txt:1: milliseconds 0 is outside", 0) == 0);
  CHECK(error_of("at 1 scanner_gap 2.5") == "f.txt:1: profiles '2.5' is not a whole number");
  CHECK(error_of("at 1 slip now") == "f.txt:1: unexpected 'now' after slip");
  CHECK(error_of("at 1 leak 10 20") == "f.txt:1: unexpected '20' after leak");
  CHECK(error_of("at -1 slip").rfind("f.txt:1: seconds -1 is outside", 0) == 0);
  CHECK(error_of("at nan slip") == "f.txt:1: seconds 'nan' is not a number");
  CHECK(error_of("at 1") .rfind("f.txt:1: missing the fault", 0) == 0);
  CHECK(error_of("on sealed") == "f.txt:1: 'on' needs EVENT N");
  CHECK(error_of("slip") == "f.txt:1: a fault starts with 'at SECONDS' or 'on EVENT N', not 'slip'");
  CHECK(error_of(std::string("at 1 slip\0", 10)) == "f.txt:1: a NUL byte (not a text file)");
}

TEST_CASE("inline --fault: one spec, same grammar", "[cell_server][faults]") {
  const FaultSpec f = parse_fault_spec("on released 1 modbus_down 250");
  CHECK(f.trigger == FaultTrigger::on_event);
  CHECK(f.event == WorldEventKind::released);
  CHECK(f.kind == FaultKind::modbus_down);
  CHECK(f.arg == 250);
  CHECK(f.line == 0);
  CHECK_THROWS_WITH(parse_fault_spec("", "--fault"), "--fault: empty fault");
  CHECK_THROWS_WITH(parse_fault_spec("at 1 slip\nat 2 slip", "--fault"), "--fault: one fault per --fault");
  CHECK_THROWS_WITH(parse_fault_spec("at 1 wobble", "--fault"), Catch::StartsWith("--fault: unknown fault 'wobble'"));
}

TEST_CASE("fault script: arbitrary bytes give a ConfigError or faults, never a crash", "[cell_server][faults]") {
  std::uint64_t state = 12345;
  const std::string alphabet = "at on 0123456789.-e sealed slip leak rsi_silence modbus_down scanner_gap #\n\t\r\xff";
  for (int round = 0; round < 3000; ++round) {
    std::string text;
    const int length = static_cast<int>(state % 60);
    for (int i = 0; i < length; ++i) {
      state = state * 6364136223846793005ULL + 1442695040888963407ULL;
      text += alphabet[(state >> 33) % alphabet.size()];
    }
    try {
      for (const FaultSpec& f : parse_fault_script(text, "fuzz")) {
        CHECK(f.line >= 1);
        CHECK(f.arg >= 0);
      }
    } catch (const ConfigError& e) {
      CHECK(std::string(e.what()).rfind("fuzz:", 0) == 0);
    }
  }
}
