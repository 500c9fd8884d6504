// The generated controller config and the driver must agree: parse the generated ETHERNET XML's
// SEND / RECEIVE lists, check that the driver's writer emits exactly the RECEIVE tags and that
// the parser accepts (and fills every field from) a telegram built from the SEND list.
#include <catch2/catch.hpp>

#include <regex>
#include <set>

#include "core/common/error.h"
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
