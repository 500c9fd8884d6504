// pelletctl check-config FILE
// Checks a cell description before the daemon is started with it: every key, type and range the
// loader checks, the cross-field checks, and for scanner.driver llt the driver's own settings
// check (container layout, transfer format), without opening any device. Valid: one summary line
// on stdout, exit 0. Invalid: every error on stdout, one a line as "<file>:<line>: <key>: <what>",
// then a count on stderr, exit 3 (bad input, as pelletcelld exits on the same file).
#include <iostream>
#include <sstream>

#include "core/common/error.h"
#include "core/config/config_loader.h"
#include "hal/llt_scanner/llt_profile_source.h"
#include "tools/pelletctl/args.h"
#include "tools/pelletctl/command.h"

namespace pelletcell::cli {
namespace {

// The driver-level refusals the loader cannot know (hal/llt_scanner): only for the driver in use.
void check_devices(const CellConfig& cell, const std::string& file, std::vector<std::string>& errors) {
  if (cell.scanner.driver != "llt") return;
  try {
    scanner::llt_settings_from(cell.scanner);
  } catch (const ConfigError& e) {
    errors.push_back(file + ": " + e.what());
  }
}

std::string summary(const CellConfig& cell, const std::string& file) {
  std::ostringstream out;
  out << file << ": valid; scanner " << cell.scanner.driver << " at " << cell.scanner.address;
  if (cell.scanner.driver == "llt") out << " (" << cell.scanner.llt.transfer_mode << ")";
  out << ", " << cell.scanner.points_per_profile << " points at " << cell.scanner.profile_rate_hz << " Hz; robot RSI on "
      << cell.robot.rsi_listen_address << ":" << cell.robot.rsi_port << " every " << cell.robot.cycle_ms
      << " ms; gripper Modbus " << cell.gripper.address << ":" << cell.gripper.port << " unit "
      << cell.gripper.unit_id << "; camera "
      << (cell.camera.enabled ? cell.camera.driver + " at " + cell.camera.address : std::string("off")) << "; "
      << cell.tubes.mouths_base_mm.size() << " tubes";
  return out.str();
}

int run(std::span<const std::string> raw) {
  const Args args(raw, {}, {});
  if (args.positional().size() != 1) throw UsageError("usage: pelletctl check-config FILE");
  const std::string& file = args.positional().front();
  CellConfigCheck check = check_cell_config_file(file);
  if (check.config) check_devices(*check.config, file, check.errors);
  if (check.errors.empty()) {
    if (check.config->scanner.driver == "llt" && !scanner::llt_driver_available()) {
      std::cerr << "note: scanner.driver llt needs a build with Aravis; this pelletctl has none\n";
    }
    std::cout << summary(*check.config, file) << "\n";
    return kExitOk;
  }
  for (const std::string& error : check.errors) std::cout << error << "\n";
  std::cerr << file << ": " << check.errors.size() << (check.errors.size() == 1 ? " error" : " errors") << "\n";
  return kExitBadInput;
}

const CommandRegistration registration{
    "check-config", "check a cell description (every error with its key) before starting the daemon", &run};

}  // namespace
}  // namespace pelletcell::cli
