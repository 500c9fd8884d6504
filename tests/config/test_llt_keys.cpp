// scanner.llt: the scanCONTROL driver's settings in the cell description (the mapping into the
// driver's LltSettings: tests/llt_scanner/test_llt_settings.cpp), the shipped files that carry them,
// and each refusal naming its key.
#include "tests/config/sim_cell_text.h"

using namespace pelletcell;
using namespace pelletcell::test;
using Catch::Matchers::Contains;

namespace {

std::string real_cell_path() {
  return std::string(PELLETCELL_SOURCE_DIR) + "/config/real-cell.example.yaml";
}

// The message for one edit of sim-cell.yaml, checked to be at the edited line.
std::string llt_error(const std::string& from, const std::string& to) {
  const std::string base = sim_cell_text();
  const std::string message = config_error(replaced(base, from, to));
  CHECK_THAT(message, Catch::StartsWith(at_line("cell.yaml", line_of(base, from))));
  return message;
}

}  // namespace

TEST_CASE("sim-cell.yaml scanner.llt holds the driver defaults", "[config][llt]") {
  const LltSpec llt = load_cell_config(sim_cell_path()).scanner.llt;
  CHECK(llt.expected_vendor == "MICRO-EPSILON");
  CHECK(llt.transfer_mode == "partial_xz");
  CHECK(llt.reflection == 0);
  CHECK(llt.transmission_feature == "TransmissionType");
  CHECK(llt.transmission_value.empty());
  CHECK(llt.trigger_value == -1);
  CHECK(llt.laser_power_value == -1);
  CHECK(llt.rearrangement_value == -1);
  CHECK(llt.container.fields == std::vector<std::string>{"x", "z"});
  CHECK_FALSE(llt.container.little_endian);
  CHECK(llt.container.profiles_per_container == 32);
  CHECK(llt.packet_size == 0);
  CHECK(llt.heartbeat_timeout_ms == 0);
  CHECK(llt.stream_timeout_ms == 0);
  CHECK(llt.aravis_buffers == 8);
  CHECK(llt.pool_buffers == 32);
  CHECK(llt.registers.exposure == 0xf0f0081cu);
  CHECK(llt.registers.idle == 0xf0f00800u);
  CHECK(llt.registers.trigger == 0xf0f00830u);
  CHECK(llt.registers.laser_power == 0xf0f00824u);
  CHECK(llt.registers.rearrangement == 0);
  CHECK(llt.registers.heartbeat_timeout == 0x938u);
}

TEST_CASE("config/real-cell.example.yaml is a valid real cell", "[config][llt]") {
  // Loaded with the real loader, so the example cannot fall behind the keys.
  const CellConfig cell = load_cell_config(real_cell_path());
  CHECK(cell.scanner.driver == "llt");
  CHECK(cell.scanner.address == "192.168.10.20");
  CHECK(cell.scanner.llt.transfer_mode == "partial_xz");
  CHECK(cell.scanner.llt.packet_size == 8000);
  CHECK(cell.scanner.llt.heartbeat_timeout_ms == 3000);
  CHECK(cell.scanner.llt.stream_timeout_ms == 1000);
  CHECK(cell.scanner.llt.trigger_value == -1);  // unverified: not written
  CHECK(cell.scanner.llt.transmission_value.empty());
  CHECK(cell.robot.rsi_listen_address == "192.168.1.2");
  CHECK(cell.camera.enabled);
  CHECK(cell.camera.driver == "aravis");
  CHECK(cell.camera.address == "192.168.11.20");
  CHECK(cell.gripper.address == "192.168.2.30");
  CHECK(cell.gripper.port == 502);
  CHECK(cell.gripper.watchdog_register == 0x1000);
}

TEST_CASE("scanner.llt values written as hex or decimal", "[config][llt]") {
  const std::string base = sim_cell_text();
  std::string text = replaced(base, "trigger_value: -1", "trigger_value: 0x1F");
  text = replaced(text, "laser_power_value: -1", "laser_power_value: 4294967295");
  text = replaced(text, "rearrangement_value: -1", "rearrangement_value: 0");
  text = replaced(text, "rearrangement: 0,", "rearrangement: 0xF0F00C10,");
  text = replaced(text, "fields: [x, z], byte_order: big_endian", "fields: [skip, z, x], byte_order: little_endian");
  const LltSpec llt = parse_cell_config(text, "cell.yaml").scanner.llt;
  CHECK(llt.trigger_value == 31);
  CHECK(llt.laser_power_value == 4294967295LL);
  CHECK(llt.rearrangement_value == 0);  // 0 is a value; -1 is "not written"
  CHECK(llt.registers.rearrangement == 0xf0f00c10u);
  CHECK(llt.container.fields == std::vector<std::string>{"skip", "z", "x"});
  CHECK(llt.container.little_endian);
}

TEST_CASE("scanner.llt refusals name the key", "[config][llt]") {
  CHECK_THAT(llt_error("exposure: 0xf0f0081c", "exposure: 0xf0f0081d"),
             Contains("scanner.llt.registers.exposure: 0xf0f0081d is not a multiple of 4 (registers are 32-bit words)"));
  CHECK_THAT(llt_error("exposure: 0xf0f0081c", "exposure: 0x1f0f0081c"),
             Contains("scanner.llt.registers.exposure: 0x1f0f0081c is out of range [0, 4294967295]"));
  CHECK_THAT(llt_error("exposure: 0xf0f0081c", "exposure: 0xf0g0"),
             Contains("scanner.llt.registers.exposure: expected an integer (decimal or 0x hex), got '0xf0g0'"));
  CHECK_THAT(llt_error("exposure: 0xf0f0081c", "exposure: 0x-4"), Contains("got '0x-4'"));
  CHECK_THAT(llt_error("exposure: 0xf0f0081c", "exposure: \"0xf0f0081c\""),
             Contains("scanner.llt.registers.exposure: expected an integer, got the quoted string"));
  CHECK_THAT(llt_error("trigger_value: -1", "trigger_value: -2"),
             Contains("scanner.llt.trigger_value: -2 is out of range [-1, 4294967295]"));
  CHECK_THAT(llt_error("laser_power_value: -1", "laser_power_value: 0x100000000"),
             Contains("scanner.llt.laser_power_value: 0x100000000 is out of range"));
  CHECK_THAT(llt_error("transfer_mode: partial_xz", "transfer_mode: stream"),
             Contains("scanner.llt.transfer_mode: 'stream' is not one of: partial_xz, full, container"));
  CHECK_THAT(llt_error("reflection: 0", "reflection: 4"), Contains("scanner.llt.reflection: 4 is out of range [0, 3]"));
  CHECK_THAT(llt_error("transmission_feature: TransmissionType", "transmission_feature: 2Type"),
             Contains("scanner.llt.transmission_feature: '2Type' is not a GenICam feature name"));
  CHECK_THAT(llt_error("fields: [x, z]", "fields: [x, y]"),
             Contains("scanner.llt.container.fields: item 1 'y' is not one of: x, z, skip"));
  CHECK_THAT(llt_error("fields: [x, z]", "fields: [x, z, x]"),
             Contains("scanner.llt.container.fields: needs exactly one z and at most one x"));
  CHECK_THAT(llt_error("fields: [x, z]", "fields: [x]"), Contains("needs exactly one z"));
  CHECK_THAT(llt_error("byte_order: big_endian", "byte_order: middle"),
             Contains("scanner.llt.container.byte_order: 'middle' is not one of: big_endian, little_endian"));
  CHECK_THAT(llt_error("profiles_per_container: 32", "profiles_per_container: 0"),
             Contains("scanner.llt.container.profiles_per_container: 0 is out of range [1, 8192]"));
  CHECK_THAT(llt_error("packet_size: 0 ", "packet_size: 100 "),
             Contains("scanner.llt.packet_size: 100 is below 576 bytes (0 leaves the device's)"));
  CHECK_THAT(llt_error("pool_buffers: 32", "pool_buffers: 1"), Contains("scanner.llt.pool_buffers: 1 is out of range [2, 4096]"));
  CHECK_THAT(llt_error("stream_timeout_ms: 0 ", "stream_timeout_ms: -5 "),
             Contains("scanner.llt.stream_timeout_ms: -5 is out of range [0, 3600000]"));
  CHECK_THAT(llt_error("pool_buffers: 32", "pol_buffers: 32"),
             Contains("scanner.llt.pol_buffers: unknown key (did you mean 'pool_buffers'?)"));
}

TEST_CASE("a missing scanner.llt key or section is named", "[config][llt]") {
  const std::string base = sim_cell_text();
  CHECK_THAT(config_error(replaced(base, "    pool_buffers: 32\n", "")), Contains("scanner.llt: missing key 'pool_buffers'"));
  const std::string without_llt = base.substr(0, base.find("  llt:\n")) + base.substr(base.find("\nrobot:\n") + 1);
  CHECK_THAT(config_error(without_llt), Contains("scanner: missing key 'llt'"));
}

TEST_CASE("a raw value with no register to write it to is refused", "[config][llt]") {
  const std::string base = sim_cell_text();
  const int line = line_of(base, "rearrangement_value: -1");
  CHECK(config_error(replaced(base, "rearrangement_value: -1", "rearrangement_value: 0x21")) ==
        at_line("cell.yaml", line) +
            "scanner.llt.rearrangement_value: 33 is set but scanner.llt.registers.rearrangement is 0 (not written): "
            "give the address or set -1");
  std::string heartbeat = replaced(base, "heartbeat_timeout_ms: 0 ", "heartbeat_timeout_ms: 3000 ");
  heartbeat = replaced(heartbeat, "heartbeat_timeout: 0x938", "heartbeat_timeout: 0");
  CHECK_THAT(config_error(heartbeat), Contains("scanner.llt.heartbeat_timeout_ms: 3000 is set but "
                                               "scanner.llt.registers.heartbeat_timeout is 0 (not written): "
                                               "give the address or set 0"));
  // The register given: fine.
  CHECK_NOTHROW(parse_cell_config(replaced(base, "heartbeat_timeout_ms: 0 ", "heartbeat_timeout_ms: 3000 "), "c"));
}

TEST_CASE("register values: only whole decimal or 0x hex integers", "[config][llt]") {
  const std::string base = sim_cell_text();
  for (const char* bad : {"0x", "0x+1", "0x 1", "0x1.0", "1.0", "1e3", "0b101", "0x7fffffffffffffff"}) {
    INFO(bad);
    CHECK_THAT(config_error(replaced(base, "trigger_value: -1", std::string("trigger_value: ") + bad)),
               Contains("scanner.llt.trigger_value: expected an integer (decimal or 0x hex)"));
  }
  for (const auto& [text, value] : std::vector<std::pair<std::string, long long>>{
           {"0XfF", 255}, {"2360", 2360}, {"+7", 7}, {"0x0", 0}, {"0xFFFFFFFF", 4294967295LL}}) {
    INFO(text);
    CHECK(parse_cell_config(replaced(base, "trigger_value: -1", "trigger_value: " + text), "c").scanner.llt.trigger_value ==
          value);
  }
}
