#pragma once
// The fault script of pelletcell-sim: one fault per line, `#` starts a comment.
//   at SECONDS FAULT [ARG]      SECONDS after the simulator started
//   on EVENT N FAULT [ARG]      when the N-th world event of that kind happens (1 = the first)
// FAULT is one of
//   rsi_silence MS              the robot sends nothing for MS (rounded up to whole cycles)
//   modbus_down MS              the Modbus server closes every client and the port for MS
//   leak [RESIDUAL_MBAR]        the cup leaks from now on (default 100 mbar: a held pellet drops)
//   slip                        the held pellet (or the next one picked) slips off the cup
//   scanner_gap PROFILES        the scanner loses that many profiles (counter and clock jump)
// Parsing is a pure function so it can be tested and fuzzed on its own.
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "sim_hal/cell/cell_world.h"

namespace pelletcell::sim {

enum class FaultKind : std::uint8_t { rsi_silence, modbus_down, leak, slip, scanner_gap };
enum class FaultTrigger : std::uint8_t { at_time, on_event };
const char* to_string(FaultKind kind);

struct FaultSpec {
  FaultTrigger trigger = FaultTrigger::at_time;
  double at_s = 0;                                    // at_time
  WorldEventKind event = WorldEventKind::sealed;      // on_event
  int event_count = 1;                                // on_event: the N-th such event (N >= 1)
  FaultKind kind = FaultKind::slip;
  double arg = 0;  // rsi_silence / modbus_down: ms; leak: residual mbar; scanner_gap: profiles
  int line = 0;    // 1-based line in its script (0 for an inline --fault)
};

inline constexpr double kDefaultLeakResidualMbar = 100;

// Parses a whole script. Throws ConfigError "SOURCE:LINE: why" on the first bad line.
std::vector<FaultSpec> parse_fault_script(std::string_view text, const std::string& source = "faults");

// One line (an inline --fault "SPEC"). Throws ConfigError "SOURCE: why".
FaultSpec parse_fault_spec(std::string_view line, const std::string& source = "--fault");

// "at 2.5 s: modbus_down 300 ms", for logs.
std::string describe(const FaultSpec& fault);

}  // namespace pelletcell::sim
