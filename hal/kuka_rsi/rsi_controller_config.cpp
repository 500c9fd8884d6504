#include "hal/kuka_rsi/rsi_controller_config.h"

#include <arpa/inet.h>

#include <Eigen/Geometry>
#include <cctype>
#include <cmath>
#include <iomanip>
#include <sstream>

#include "core/common/error.h"

namespace pelletcell::rsi {
namespace {

void element(std::ostringstream& out, std::string_view tag, std::string_view type, std::string_view index,
             std::optional<int> holdon = std::nullopt) {
  out << "      <ELEMENT TAG=\"" << tag << "\" TYPE=\"" << type << "\" INDX=\"" << index << "\"";
  if (holdon) out << " HOLDON=\"" << *holdon << "\"";
  out << " />\n";
}

// Value of attribute `key` in the tag text `tag` ("<ELEMENT TAG="x" ... />"); empty if absent.
std::optional<std::string> attribute(std::string_view tag, std::string_view key) {
  std::size_t pos = 0;
  while ((pos = tag.find(key, pos)) != std::string_view::npos) {
    const bool starts_word = pos > 0 && (tag[pos - 1] == ' ' || tag[pos - 1] == '\t' || tag[pos - 1] == '\n');
    std::size_t eq = pos + key.size();
    while (eq < tag.size() && tag[eq] == ' ') ++eq;
    if (starts_word && eq < tag.size() && tag[eq] == '=') {
      std::size_t q = eq + 1;
      while (q < tag.size() && tag[q] == ' ') ++q;
      if (q >= tag.size() || (tag[q] != '"' && tag[q] != '\'')) return std::nullopt;
      const auto end = tag.find(tag[q], q + 1);
      if (end == std::string_view::npos) return std::nullopt;
      return std::string(tag.substr(q + 1, end - q - 1));
    }
    pos += key.size();
  }
  return std::nullopt;
}

std::string_view section(std::string_view xml, std::string_view name, std::size_t& offset) {
  // Built with append: operator+ on a temporary trips GCC 12's -Wrestrict false positive.
  std::string open(1, '<'), close("</");
  open.append(name).push_back('>');
  close.append(name).push_back('>');
  const auto begin = xml.find(open);
  if (begin == std::string_view::npos) {
    offset = 0;
    throw FileFormatError("ETHERNET config: no " + open + " section");
  }
  const auto end = xml.find(close, begin);
  if (end == std::string_view::npos) {
    offset = begin;
    throw FileFormatError("ETHERNET config: offset " + std::to_string(begin) + ": " + open + " is not closed");
  }
  offset = begin + open.size();
  return xml.substr(offset, end - offset);
}

std::string text_of(std::string_view xml, std::string_view name) {
  std::size_t offset = 0;
  std::string_view s = section(xml, name, offset);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return std::string(s);
}

std::vector<ConfigElement> elements(std::string_view xml, std::string_view list) {
  std::size_t base = 0;
  const std::string_view body = section(xml, list, base);
  std::vector<ConfigElement> out;
  std::size_t pos = 0;
  while ((pos = body.find("<ELEMENT", pos)) != std::string_view::npos) {
    if (pos + 8 < body.size() && body[pos + 8] == 'S') {  // <ELEMENTS>
      pos += 9;
      continue;
    }
    const auto end = body.find('>', pos);
    if (end == std::string_view::npos) {
      throw FileFormatError("ETHERNET config: offset " + std::to_string(base + pos) + ": unterminated ELEMENT");
    }
    const std::string_view tag = body.substr(pos, end - pos);
    ConfigElement e;
    const auto name = attribute(tag, "TAG");
    if (!name || name->empty()) {
      throw FileFormatError("ETHERNET config: offset " + std::to_string(base + pos) + ": ELEMENT without TAG");
    }
    e.tag = *name;
    e.type = attribute(tag, "TYPE").value_or("");
    e.index = attribute(tag, "INDX").value_or("");
    if (const auto h = attribute(tag, "HOLDON")) {
      if (*h != "0" && *h != "1") {
        throw FileFormatError("ETHERNET config: offset " + std::to_string(base + pos) + ": HOLDON must be 0 or 1");
      }
      e.holdon = *h == "1" ? 1 : 0;
    }
    out.push_back(std::move(e));
    pos = end;
  }
  return out;
}

std::string frame_text(const KukaFrame& f) {
  std::ostringstream out;
  out << std::fixed << std::setprecision(3) << "{X " << f.x_mm << ", Y " << f.y_mm << ", Z " << f.z_mm << ", A "
      << f.a_deg << ", B " << f.b_deg << ", C " << f.c_deg << "}";
  return out.str();
}

std::string number(double v, int decimals = 3) {
  std::ostringstream out;
  out << std::fixed << std::setprecision(decimals) << v;
  return out.str();
}

const char* kCartKeys[] = {"X", "Y", "Z", "A", "B", "C"};
const char* kAxisKeys[] = {"A1", "A2", "A3", "A4", "A5", "A6"};

}  // namespace

void validate(const ControllerConfigSettings& s) {
  if (s.cycle_ms != 4 && s.cycle_ms != 12) {
    throw ConfigError("rsi-config: cycle must be 4 (#IPO_FAST) or 12 (#IPO) ms, got " + std::to_string(s.cycle_ms));
  }
  if (s.sensor_port == 0) throw ConfigError("rsi-config: port must be in [1, 65535]");
  in_addr address{};
  if (inet_pton(AF_INET, s.sensor_ip.c_str(), &address) != 1) {
    throw ConfigError("rsi-config: '" + s.sensor_ip + "' is not an IPv4 address");
  }
  if (s.sentype.empty() || s.sentype.find_first_of("<>&\"' ") != std::string::npos) {
    throw ConfigError("rsi-config: SENTYPE '" + s.sentype + "' must be a non-empty plain word");
  }
  if (s.names.cart_correction.empty() && s.names.axis_correction.empty()) {
    throw ConfigError("rsi-config: neither a Cartesian nor an axis correction element is configured");
  }
  if (s.timeout_cycles < 1) throw ConfigError("rsi-config: timeout must be >= 1 cycle");
}

RsiReturnPath return_path_from(const CellConfig& cell) {
  RsiReturnPath p;
  p.rsi_start = cell.robot.rsi_start;
  p.T_flange_tcp = cell.gripper.T_flange_tcp;
  p.safe_z_mm = cell.picking.transfer_height_mm;
  p.retract_mm = cell.picking.approach_distance_mm;
  p.slow_mm_s = cell.picking.approach_speed_mm_s;
  p.fast_mm_s = 0.8 * cell.robot.max_speed_mm_s;
  p.turn_deg_s = cell.robot.max_angular_speed_deg_s;
  validate(p);
  return p;
}

void validate(const RsiReturnPath& p) {
  for (const double v : {p.slow_mm_s, p.fast_mm_s, p.turn_deg_s}) {
    if (!(v > 0) || !std::isfinite(v)) throw ConfigError("rsi return path: speeds must be > 0");
  }
  if (!(p.retract_mm >= 0) || !std::isfinite(p.safe_z_mm)) {
    throw ConfigError("rsi return path: retract must be >= 0 and the safe height finite");
  }
  const double cup_z = (to_isometry(p.rsi_start) * to_isometry(p.T_flange_tcp)).translation().z();
  if (cup_z < p.safe_z_mm - 1e-6) {
    throw ConfigError("robot.rsi_start puts the cup at z " + number(cup_z, 1) + ", below picking.transfer_height " +
                      number(p.safe_z_mm, 1) + ": the way back to the RSI start pose would leave the safe height");
  }
}

std::string send_tag_element(std::string_view tag) {
  if (tag.substr(0, 4) == "DEF_") return std::string(tag.substr(4));
  return std::string(tag);
}

std::string ethernet_config_xml(const ControllerConfigSettings& s) {
  validate(s);
  const auto& n = s.names;
  std::ostringstream out;
  out << "<ROOT>\n"
      << "  <!-- Generated by pelletctl rsi-config; do not edit. Set on the ETHERNET object of the RSI\n"
      << "       context: Timeout " << s.timeout_cycles << ", Precision " << s.precision
      << ", this file as its config. -->\n"
      << "  <CONFIG>\n"
      << "    <IP_NUMBER>" << s.sensor_ip << "</IP_NUMBER>\n"
      << "    <PORT>" << s.sensor_port << "</PORT>\n"
      << "    <SENTYPE>" << s.sentype << "</SENTYPE>\n"
      << "    <ONLYSEND>FALSE</ONLYSEND>\n"
      << "  </CONFIG>\n"
      << "  <SEND>\n    <ELEMENTS>\n";
  element(out, "DEF_" + n.actual_pose, "DOUBLE", "INTERNAL");
  if (s.send_setpoints) element(out, "DEF_" + n.setpoint_pose, "DOUBLE", "INTERNAL");
  element(out, "DEF_" + n.actual_axes, "DOUBLE", "INTERNAL");
  if (s.send_setpoints) element(out, "DEF_" + n.setpoint_axes, "DOUBLE", "INTERNAL");
  element(out, "DEF_" + n.delay, "LONG", "INTERNAL");
  int index = 1;
  for (const auto& input : n.digital_inputs) element(out, input, "LONG", std::to_string(index++));
  out << "    </ELEMENTS>\n  </SEND>\n  <RECEIVE>\n    <ELEMENTS>\n";
  // HOLDON="1" everywhere: with #ABSOLUTE and HOLDON="0" one late reply resets the correction
  // to zero, i.e. a jump back to the start pose.
  index = 1;
  if (!n.cart_correction.empty()) {
    for (const char* key : kCartKeys) element(out, n.cart_correction + "." + key, "DOUBLE", std::to_string(index++), 1);
  }
  if (!n.axis_correction.empty()) {
    for (const char* key : kAxisKeys) element(out, n.axis_correction + "." + key, "DOUBLE", std::to_string(index++), 1);
  }
  if (!n.stop.empty()) element(out, n.stop, "BOOL", std::to_string(index++), 1);
  out << "    </ELEMENTS>\n  </RECEIVE>\n</ROOT>\n";
  return out.str();
}

std::string krl_program(const ControllerConfigSettings& s) {
  validate(s);
  const RsiReturnPath& r = s.return_path;
  validate(r);
  const char* mode = s.absolute ? "#ABSOLUTE" : "#RELATIVE";
  const char* ipo = s.cycle_ms == 4 ? "#IPO_FAST" : "#IPO";
  std::ostringstream out;
  out << "&ACCESS RVP\n&REL 1\nDEF " << s.name << "( )\n"
      << "; Generated by pelletctl rsi-config together with " << s.name << ".xml; do not edit.\n"
      << "; Sensor PC " << s.sensor_ip << ":" << s.sensor_port << ", SENTYPE " << s.sentype << ", "
      << s.cycle_ms << " ms cycle (" << ipo << "), corrections " << mode << " in the BASE frame.\n"
      << "; The RSI context " << s.name << ".rsix (made in RSIVisual) holds the ETHERNET object\n"
      << "; (config " << s.name << ".xml, Timeout " << s.timeout_cycles << ", Precision " << s.precision
      << ") and the POSCORR correction limits; pelletcell stays inside them.\n"
      << "DECL INT ret\nDECL INT CONTID\nDECL POS XRSI_START\nDECL FRAME TOOL_CUP\n"
      << "DECL POS P_CUP\nDECL POS P_UP\nDECL POS P_START_CUP\nDECL REAL SAFE_Z\n\n"
      << "; Every RSI session starts here (robot.rsi_start, flange in BASE): the sensor side plans\n"
      << "; from it and the correction limits count from it; pelletcelld checks each session's first RIst.\n"
      << "XRSI_START = " << frame_text(r.rsi_start) << "\n"
      << "; The suction cup (gripper.T_flange_tcp), tool of the way back.\n"
      << "TOOL_CUP = " << frame_text(r.T_flange_tcp) << "\n"
      << "; Cup height clear of the bin walls, the pile and the tubes (picking.transfer_height).\n"
      << "SAFE_Z = " << number(r.safe_z_mm) << "\n"
      << "P_START_CUP = XRSI_START : TOOL_CUP\n\n"
      << "ret = RSI_CREATE(\"" << s.name << ".rsix\", CONTID, TRUE)\n"
      << "IF (ret <> RSIOK) THEN\n  HALT\nENDIF\n\n"
      << "LOOP\n"
      << "  ; Back to the start pose before every RSI_ON, from wherever the last session left the\n"
      << "  ; robot, maybe with a part on the cup (the outputs keep the vacuum): below SAFE_Z back out\n"
      << "  ; along the cup axis (the approach line of a pick, the axis of a tube) if that raises the\n"
      << "  ; cup, rise straight up to SAFE_Z, then a straight line to the start pose (the cup stays\n"
      << "  ; at or above SAFE_Z: both ends are).\n"
      << "  $TOOL = TOOL_CUP\n"
      << "  $VEL.ORI1 = " << number(r.turn_deg_s, 1) << "\n"
      << "  $VEL.ORI2 = " << number(r.turn_deg_s, 1) << "\n"
      << "  $VEL.CP = " << number(r.slow_mm_s / 1000.0) << "  ; m/s (picking.approach_speed)\n"
      << "  P_CUP = $POS_ACT\n"
      << "  IF P_CUP.Z < SAFE_Z THEN\n"
      << "    P_UP = P_CUP : {X 0.000, Y 0.000, Z " << number(-r.retract_mm) << ", A 0.000, B 0.000, C 0.000}\n"
      << "    IF P_UP.Z > P_CUP.Z THEN\n"
      << "      LIN P_UP\n"
      << "      P_CUP = $POS_ACT\n"
      << "    ENDIF\n"
      << "    IF P_CUP.Z < SAFE_Z THEN\n"
      << "      P_CUP.Z = SAFE_Z\n"
      << "      LIN P_CUP\n"
      << "    ENDIF\n"
      << "  ENDIF\n"
      << "  $VEL.CP = " << number(r.fast_mm_s / 1000.0) << "  ; m/s (0.8 robot.max_speed)\n"
      << "  LIN P_START_CUP\n"
      << "  $TOOL = $NULLFRAME  ; RSI runs in tool 0: RIst and RKorr are flange poses\n\n"
      << "  ret = RSI_ON(" << mode << ", " << ipo << ")\n"
      << "  IF (ret <> RSIOK) THEN\n    HALT\n  ENDIF\n"
      << "  ; Sensor-guided motion until the sensor sends Stop = 1 (or RSI stops on a fault).\n"
      << "  RSI_MOVECORR()\n"
      << "  ret = RSI_OFF()\n"
      << "ENDLOOP\n\n"
      << "ret = RSI_DELETE(CONTID)\n"
      << "END\n";
  return out.str();
}

EthernetConfig parse_ethernet_config(std::string_view xml) {
  EthernetConfig c;
  std::size_t offset = 0;
  const std::string_view config = section(xml, "CONFIG", offset);
  c.ip_number = text_of(config, "IP_NUMBER");
  c.port = text_of(config, "PORT");
  c.sentype = text_of(config, "SENTYPE");
  c.only_send = text_of(config, "ONLYSEND");
  c.send = elements(xml, "SEND");
  c.receive = elements(xml, "RECEIVE");
  return c;
}

}  // namespace pelletcell::rsi
