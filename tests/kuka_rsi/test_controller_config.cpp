// The generated controller config and the driver must agree: parse the generated ETHERNET XML's
// SEND / RECEIVE lists, check that the driver's writer emits exactly the RECEIVE tags and that
// the parser accepts (and fills every field from) a telegram built from the SEND list.
#include <catch2/catch.hpp>

#include <fstream>
#include <regex>
#include <set>
#include <sstream>

#include "core/common/error.h"
#include "core/config/config_loader.h"
#include "hal/kuka_rsi/rsi_controller_config.h"
#include "hal/kuka_rsi/rsi_driver.h"

using namespace pelletcell;
using namespace pelletcell::rsi;

namespace {

// Every "Element.Attribute" (for attributes) and "Element" (for text elements) in a Sen reply,
// except IPOC, which the controller handles implicitly.
std::set<std::string> emitted_tags(const std::string& sen, const RsiTelegramNames& names) {
  std::set<std::string> tags;
  const std::regex element(R"(<(\w+)((?:\s+\w+="[^"]*")*)\s*(/?)>)");
  const std::regex attribute(R"((\w+)=\"[^\"]*\")");
  for (auto it = std::sregex_iterator(sen.begin(), sen.end(), element); it != std::sregex_iterator(); ++it) {
    const std::string name = (*it)[1];
    if (name == names.sen_root || name == names.ipoc) continue;
    const std::string attributes = (*it)[2];
    if ((*it)[3] == "/") {
      for (auto a = std::sregex_iterator(attributes.begin(), attributes.end(), attribute); a != std::sregex_iterator(); ++a) {
        tags.insert(name + "." + std::string((*a)[1]));
      }
    } else {
      tags.insert(name);
    }
  }
  return tags;
}

// A Rob telegram with one element per SEND tag, values chosen per element so that we can check
// they arrive where they belong.
std::string telegram_from_send_list(const EthernetConfig& config) {
  std::string t = "<Rob Type=\"KUKA\">";
  double value = 1;
  for (const auto& e : config.send) {
    const std::string name = send_tag_element(e.tag);
    const auto six = [&](std::initializer_list<const char*> keys) {
      t += "<" + name;
      for (const char* k : keys) t += std::string(" ") + k + "=\"" + std::to_string(value++) + "\"";
      t += "/>";
    };
    if (name == "RIst" || name == "RSol") {
      six({"X", "Y", "Z", "A", "B", "C"});
    } else if (name == "AIPos" || name == "ASPos") {
      six({"A1", "A2", "A3", "A4", "A5", "A6"});
    } else if (name == "Delay") {
      t += "<Delay D=\"1\"/>";
    } else {
      t += "<" + name + ">" + std::to_string(static_cast<int>(value++)) + "</" + name + ">";
    }
  }
  return t + "<IPOC>123456</IPOC></Rob>";
}

ControllerConfigSettings settings_with_everything() {
  ControllerConfigSettings s;
  s.names.axis_correction = "AK";
  s.names.digital_inputs = {"DiL", "Digin"};
  return s;
}

}  // namespace

TEST_CASE("the writer emits exactly the RECEIVE tags of the generated config") {
  for (const auto& s : {ControllerConfigSettings{}, settings_with_everything()}) {
    const EthernetConfig config = parse_ethernet_config(ethernet_config_xml(s));
    std::set<std::string> receive;
    for (const auto& e : config.receive) {
      receive.insert(e.tag);
      CHECK(e.holdon == 1);  // a late cycle must never reset an absolute correction
      CHECK(e.type == (e.tag == s.names.stop ? "BOOL" : "DOUBLE"));
    }
    CHECK(receive.size() == config.receive.size());  // no duplicates

    SenFields fields;
    fields.ipoc_text = "123456";
    std::array<char, 2048> buffer{};
    SenFormat format;
    format.sentype = s.sentype;
    const std::size_t n = write_sen(buffer, fields, s.names, format);
    REQUIRE(n > 0);
    CHECK(emitted_tags(std::string(buffer.data(), n), s.names) == receive);
    CHECK(config.sentype == format.sentype);
  }
}

TEST_CASE("the parser accepts and fills every field of a telegram built from the SEND list") {
  const auto s = settings_with_everything();
  const EthernetConfig config = parse_ethernet_config(ethernet_config_xml(s));
  CHECK(config.ip_number == s.sensor_ip);
  CHECK(config.port == std::to_string(s.sensor_port));
  CHECK(config.only_send == "FALSE");
  const std::string telegram = telegram_from_send_list(config);
  RobTelegram rob;
  REQUIRE(parse_rob(telegram, s.names, rob).ok());
  CHECK(rob.ipoc == 123456u);
  CHECK(rob.has_actual_pose);
  CHECK(rob.has_setpoint_pose);
  CHECK(rob.has_actual_axes);
  CHECK(rob.has_setpoint_axes);
  CHECK(rob.has_delay);
  CHECK(rob.digital_inputs_present == 0b11u);
  CHECK(rob.actual_pose[0] == 1.0);  // RIst is first in SEND, so it got 1..6
}

TEST_CASE("the KRL program starts RSI with the cycle's interpolation mode") {
  ControllerConfigSettings s;
  CHECK_THAT(krl_program(s), Catch::Contains("RSI_ON(#ABSOLUTE, #IPO_FAST)") && Catch::Contains("RSI_MOVECORR()") &&
                                 Catch::Contains("RSI_OFF()") && Catch::Contains("RSI_DELETE(CONTID)"));
  s.cycle_ms = 12;
  s.absolute = false;
  CHECK_THAT(krl_program(s), Catch::Contains("RSI_ON(#RELATIVE, #IPO)"));
}

TEST_CASE("settings the controller would refuse are rejected") {
  ControllerConfigSettings s;
  s.cycle_ms = 8;
  CHECK_THROWS_AS(ethernet_config_xml(s), ConfigError);
  s = {};
  s.sensor_ip = "host.example";
  CHECK_THROWS_AS(krl_program(s), ConfigError);
  s = {};
  s.sentype = "a b";
  CHECK_THROWS_AS(ethernet_config_xml(s), ConfigError);
}

TEST_CASE("a malformed ETHERNET config is a FileFormatError") {
  CHECK_THROWS_AS(parse_ethernet_config("<ROOT></ROOT>"), FileFormatError);
  CHECK_THROWS_AS(parse_ethernet_config("<ROOT><CONFIG><IP_NUMBER>1</IP_NUMBER></CONFIG></ROOT>"), FileFormatError);
  CHECK_THROWS_AS(parse_ethernet_config("<ROOT><CONFIG><IP_NUMBER>1</IP_NUMBER><PORT>1</PORT><SENTYPE>x</SENTYPE>"
                                        "<ONLYSEND>FALSE</ONLYSEND></CONFIG><SEND><ELEMENTS><ELEMENT TYPE=\"x\"/>"
                                        "</ELEMENTS></SEND><RECEIVE></RECEIVE></ROOT>"),
                  FileFormatError);
}

TEST_CASE("the driver settings take every telegram name from the cell config") {
  RobotSpec robot;
  auto& t = robot.telegram;
  t = {"Rb", "Sn", "Pact", "Pset", "Jact", "Jset", "Ext", "Dly", "Stamp", "Korr", "AK", "Halt", "Msg", {"DiL", "Digin"}};
  const RsiTelegramNames n = settings_from(robot).names;
  CHECK(n.rob_root == "Rb");
  CHECK(n.sen_root == "Sn");
  CHECK(n.actual_pose == "Pact");
  CHECK(n.setpoint_pose == "Pset");
  CHECK(n.actual_axes == "Jact");
  CHECK(n.setpoint_axes == "Jset");
  CHECK(n.external_axes == "Ext");
  CHECK(n.delay == "Dly");
  CHECK(n.ipoc == "Stamp");
  CHECK(n.cart_correction == "Korr");
  CHECK(n.axis_correction == "AK");
  CHECK(n.stop == "Halt");
  CHECK(n.message == "Msg");
  CHECK(n.digital_inputs == std::vector<std::string>{"DiL", "Digin"});

  // With them, the generated controller config declares exactly the elements the driver reads
  // and writes, and a telegram in these names parses (KUKA's names no longer do).
  ControllerConfigSettings s;
  s.names = n;
  const EthernetConfig config = parse_ethernet_config(ethernet_config_xml(s));
  const std::set<std::string> readable{n.actual_pose, n.setpoint_pose, n.actual_axes, n.setpoint_axes, n.delay,
                                       "DiL", "Digin"};
  for (const auto& e : config.send) CHECK(readable.count(send_tag_element(e.tag)) == 1);
  SenFields fields;
  fields.ipoc_text = "4242";
  std::array<char, 2048> reply{};
  const std::size_t reply_size = write_sen(reply, fields, n, SenFormat{});
  REQUIRE(reply_size > 0);
  const std::string sen(reply.data(), reply_size);
  std::set<std::string> receive;
  for (const auto& e : config.receive) receive.insert(e.tag);
  CHECK(emitted_tags(sen, n) == receive);

  RobTelegram written;
  written.has_actual_pose = written.has_delay = written.has_ipoc = true;
  written.actual_pose = {1, 2, 3, 4, 5, 6};
  written.delay = 2;
  written.ipoc = 4242;
  std::array<char, 4096> buffer{};
  const std::size_t size = write_rob(buffer, written, n, RobFormat{});
  REQUIRE(size > 0);
  const std::string_view text(buffer.data(), size);
  RobTelegram rob;
  REQUIRE(parse_rob(text, n, rob).ok());
  CHECK(rob.actual_pose[2] == 3.0);
  CHECK(rob.delay == 2);
  CHECK(rob.ipoc == 4242u);
  CHECK_FALSE(parse_rob(text, RsiTelegramNames{}, rob).ok());
}

namespace {

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}

// "NAME = {X 1.000, Y ..., C ...}" of the KRL text, read back.
KukaFrame krl_frame(const std::string& krl, const std::string& name) {
  const std::regex re(name + R"( = \{X (\S+), Y (\S+), Z (\S+), A (\S+), B (\S+), C (\S+)\})");
  std::smatch m;
  if (!std::regex_search(krl, m, re)) throw std::runtime_error(name + " not in the KRL program");
  return {std::stod(m[1]), std::stod(m[2]), std::stod(m[3]), std::stod(m[4]), std::stod(m[5]), std::stod(m[6])};
}

double krl_number(const std::string& krl, const std::string& pattern) {
  std::smatch m;
  if (!std::regex_search(krl, m, std::regex(pattern))) throw std::runtime_error(pattern + " not in the KRL program");
  return std::stod(m[1]);
}

void check_same(const KukaFrame& a, const KukaFrame& b) {
  CHECK(a.x_mm == Approx(b.x_mm).margin(5e-4));
  CHECK(a.y_mm == Approx(b.y_mm).margin(5e-4));
  CHECK(a.z_mm == Approx(b.z_mm).margin(5e-4));
  CHECK(a.a_deg == Approx(b.a_deg).margin(5e-4));
  CHECK(a.b_deg == Approx(b.b_deg).margin(5e-4));
  CHECK(a.c_deg == Approx(b.c_deg).margin(5e-4));
}

}  // namespace

// The KRL program of config/sim-cell.yaml, byte for byte (tests/kuka_rsi/golden/; reviewed by
// hand: the way back before every RSI_ON in the LOOP, tool 0 for RSI). A change to the program
// shows up here and must be reviewed and the golden file replaced on purpose.
TEST_CASE("the KRL program of the simulated cell equals its reviewed golden copy") {
  const CellConfig cell = load_cell_config(PELLETCELL_SOURCE_DIR "/config/sim-cell.yaml");
  ControllerConfigSettings s;
  s.names = telegram_names_from(cell.robot.telegram);
  s.timeout_cycles = cell.robot.rsi_timeout_cycles;
  s.absolute = cell.robot.absolute_corrections;
  s.sensor_ip = "192.168.1.20";
  s.return_path = return_path_from(cell);
  const std::string golden = read_text(PELLETCELL_SOURCE_DIR "/tests/kuka_rsi/golden/pelletcell_rsi.src");
  REQUIRE_FALSE(golden.empty());
  CHECK(krl_program(s) == golden);
}

// The simulated robot plays the way back from the same RsiReturnPath (sim_hal/robot); read the
// values back out of the program, so that the program and the simulation cannot drift apart.
TEST_CASE("the KRL way back round-trips: the program's start pose, cup, height and speeds are the cell config's") {
  const CellConfig cell = load_cell_config(PELLETCELL_SOURCE_DIR "/config/sim-cell.yaml");
  ControllerConfigSettings s;
  s.return_path = return_path_from(cell);
  s.return_path.retract_mm = 42.5;  // not the defaults, so that nothing passes by accident
  s.return_path.safe_z_mm = 310;
  s.return_path.fast_mm_s = 180;
  const std::string krl = krl_program(s);
  check_same(krl_frame(krl, "XRSI_START"), cell.robot.rsi_start);
  check_same(krl_frame(krl, "TOOL_CUP"), cell.gripper.T_flange_tcp);
  CHECK(krl_number(krl, R"(SAFE_Z = (\S+))") == Approx(310));
  CHECK(krl_number(krl, R"(P_UP = P_CUP : \{X 0.000, Y 0.000, Z (\S+),)") == Approx(-42.5));
  CHECK(krl_number(krl, R"(\$VEL.CP = (\S+)  ; m/s \(picking)") * 1000 == Approx(cell.picking.approach_speed_mm_s));
  CHECK(krl_number(krl, R"(\$VEL.CP = (\S+)  ; m/s \(0.8)") * 1000 == Approx(180));
  CHECK(krl_number(krl, R"(\$VEL.ORI1 = (\S+))") == Approx(cell.robot.max_angular_speed_deg_s));
  // Order: the way back, then RSI_ON, inside the LOOP; RSI in tool 0.
  const auto at = [&](const char* text) { return krl.find(text); };
  CHECK(at("LOOP") < at("LIN P_UP"));
  CHECK(at("LIN P_UP") < at("LIN P_CUP"));
  CHECK(at("LIN P_CUP") < at("LIN P_START_CUP"));
  CHECK(at("LIN P_START_CUP") < at("$TOOL = $NULLFRAME"));
  CHECK(at("$TOOL = $NULLFRAME") < at("RSI_ON("));
  CHECK(at("RSI_OFF()") < at("ENDLOOP"));
  CHECK(krl.find("ENDLOOP") != std::string::npos);
}

TEST_CASE("a way back that would leave the safe height is refused") {
  CellConfig cell = load_cell_config(PELLETCELL_SOURCE_DIR "/config/sim-cell.yaml");
  cell.robot.rsi_start.z_mm = 400;  // cup at 250, below picking.transfer_height 300
  CHECK_THROWS_WITH(return_path_from(cell), Catch::Contains("robot.rsi_start puts the cup at z 250.0") &&
                                                Catch::Contains("below picking.transfer_height 300.0"));
  ControllerConfigSettings s;
  s.return_path.slow_mm_s = 0;
  CHECK_THROWS_AS(krl_program(s), ConfigError);
}
