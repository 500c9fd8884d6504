// pelletctl rsi-config --sentype NAME --ip ADDR --port PORT [--cycle 4|12] -o DIR
// Writes the controller side of the RSI link, generated from the same names the driver uses:
// DIR/pelletcell_rsi.xml (ETHERNET object config: SEND / RECEIVE lists, HOLDON="1") and
// DIR/pelletcell_rsi.src (KRL: RSI_CREATE, RSI_ON(#ABSOLUTE, #IPO_FAST or #IPO), RSI_MOVECORR).
// Prints the paths written, one a line. Element names (robot.telegram), the ETHERNET Timeout
// and #ABSOLUTE / #RELATIVE come from the cell config (default_config_path()), as for rsi-move.
#include <filesystem>
#include <fstream>
#include <iostream>

#include "core/common/error.h"
#include "core/config/config_loader.h"
#include "hal/kuka_rsi/rsi_driver.h"
#include "hal/kuka_rsi/rsi_controller_config.h"
#include "tools/pelletctl/args.h"
#include "tools/pelletctl/command.h"

namespace pelletcell::cli {
namespace {

void write_file(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  out.close();
  if (!out) throw Error(path.string() + ": cannot write");
}

int run(std::span<const std::string> raw) {
  const Args args(raw, {"--sentype", "--ip", "--port", "--cycle", "-o"}, {});
  if (!args.positional().empty()) throw UsageError("unexpected argument '" + args.positional().front() + "'");
  rsi::ControllerConfigSettings settings;
  const CellConfig cell = load_cell_config(default_config_path());
  settings.names = rsi::telegram_names_from(cell.robot.telegram);
  settings.timeout_cycles = cell.robot.rsi_timeout_cycles;
  settings.absolute = cell.robot.absolute_corrections;
  settings.return_path = rsi::return_path_from(cell);  // the way back to robot.rsi_start before RSI_ON
  settings.sentype = args.require("--sentype");
  settings.sensor_ip = args.require("--ip");
  const long port = parse_int(args.require("--port"), "--port");
  if (port < 1 || port > 65535) throw UsageError("--port: " + std::to_string(port) + " is out of range [1, 65535]");
  settings.sensor_port = static_cast<std::uint16_t>(port);
  settings.cycle_ms = static_cast<int>(args.get_int("--cycle", 4));
  if (settings.cycle_ms != 4 && settings.cycle_ms != 12) throw UsageError("--cycle must be 4 or 12");
  const std::filesystem::path dir = args.require("-o");
  try {
    rsi::validate(settings);
  } catch (const ConfigError& e) {
    throw UsageError(e.what());
  }
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw Error(dir.string() + ": cannot create: " + ec.message());
  const auto xml = dir / (settings.name + ".xml");
  const auto krl = dir / (settings.name + ".src");
  write_file(xml, rsi::ethernet_config_xml(settings));
  write_file(krl, rsi::krl_program(settings));
  std::cout << xml.string() << "\n" << krl.string() << "\n";
  return kExitOk;
}

const CommandRegistration registration{
    "rsi-config", "write the controller's RSI ETHERNET config XML and KRL program", &run};

}  // namespace
}  // namespace pelletcell::cli
