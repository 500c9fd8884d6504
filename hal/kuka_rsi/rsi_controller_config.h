#pragma once
// The controller side of the link, generated from the same names the driver reads and writes so
// that both always agree: the ETHERNET object's XML config (SEND / RECEIVE element lists) and
// the KRL program that starts RSI. Never edit the generated files on the controller.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/config/cell_config.h"
#include "core/geometry/kuka.h"
#include "hal/kuka_rsi/rsi_telegram.h"

namespace pelletcell::rsi {

// How the KRL program brings the robot back to the RSI start pose before every RSI_ON, so that
// every session starts at robot.rsi_start (docs/daemon.md, "Where an RSI session starts"):
// below safe_z the cup first backs out along its own axis (the approach line of a pick, the axis
// of a tube) by retract_mm, if that raises it, then rises straight up to safe_z, then moves
// (cup tool, straight line, so never below safe_z) to the start pose. Written into the program by
// krl_program() and played by the simulated robot (sim_hal/robot) from the same values.
struct RsiReturnPath {
  KukaFrame rsi_start{500, 0, 500, 0, 0, 180};  // flange pose, base frame (robot.rsi_start)
  KukaFrame T_flange_tcp{80, 0, 150, 0, 0, 0};  // the cup: tool of the return moves
  double safe_z_mm = 300;   // cup height clear of walls, pile and tubes (picking.transfer_height)
  double retract_mm = 30;   // picking.approach_distance
  double slow_mm_s = 50;    // retract and rise (picking.approach_speed)
  double fast_mm_s = 200;   // to the start pose (0.8 robot.max_speed: the controller's transfer speed)
  double turn_deg_s = 45;   // robot.max_angular_speed
};

// From the cell config. ConfigError when the start pose puts the cup below safe_z (the last
// segment would then leave the safe height) or a speed is not positive.
RsiReturnPath return_path_from(const CellConfig& cell);
void validate(const RsiReturnPath& path);

struct ControllerConfigSettings {
  std::string sensor_ip = "127.0.0.1";  // the sensor PC, where the controller sends
  std::uint16_t sensor_port = 49152;
  std::string sentype = "ImFree";
  int cycle_ms = 4;             // 4: RSI_ON(..., #IPO_FAST); 12: #IPO
  int timeout_cycles = 100;     // ETHERNET object Timeout (set in the RSI context)
  int precision = 5;            // ETHERNET object Precision (decimals the robot sends)
  bool absolute = true;         // #ABSOLUTE or #RELATIVE
  bool send_setpoints = true;   // also send RSol / ASPos
  std::string name = "pelletcell_rsi";  // file names and the KRL DEF name
  RsiTelegramNames names;
  RsiReturnPath return_path;    // the way back to the start pose before every RSI_ON
};

// Throws ConfigError for values the controller would refuse (cycle, port, empty names).
void validate(const ControllerConfigSettings& settings);

std::string ethernet_config_xml(const ControllerConfigSettings& settings);
std::string krl_program(const ControllerConfigSettings& settings);

// What a controller-side ETHERNET config declares, read back (for the round-trip checks and to
// compare a config found on a controller with ours).
struct ConfigElement {
  std::string tag;   // "DEF_RIst", "RKorr.X", "Stop", ...
  std::string type;  // DOUBLE, LONG, BOOL, STRING
  std::string index; // INDX: "INTERNAL" or a number
  std::optional<int> holdon;
};

struct EthernetConfig {
  std::string ip_number, port, sentype, only_send;
  std::vector<ConfigElement> send, receive;
};

// Throws FileFormatError naming the offset when the XML is not an ETHERNET config.
EthernetConfig parse_ethernet_config(std::string_view xml);

// The telegram element a SEND tag produces: "DEF_RIst" -> "RIst"; user tags are used as is.
std::string send_tag_element(std::string_view tag);

}  // namespace pelletcell::rsi
