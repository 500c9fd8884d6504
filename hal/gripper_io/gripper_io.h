#pragma once
// The gripper as the cell controller sees it: commands go to a driver thread and come back as a
// future; the latest input status is readable at any time without waiting for the device.
// One interface for both tool types (vacuum cup, two-finger). Never call this from the RSI thread:
// submit() takes the queue mutex; status() copies the latest published snapshot (its lock is held
// for a pointer copy only, never across device I/O). See docs/gripper-io.md.
#include <chrono>
#include <cstdint>
#include <future>
#include <memory>
#include <string>
#include <vector>

#include "core/config/cell_config.h"

namespace pelletcell::gripper {

enum class GripperTool : std::uint8_t { vacuum, two_finger };
// unconfigured -> configure() -> inactive -> activate() -> connecting -> connected;
// connected <-> reconnecting (link lost, backoff); connected <-> faulted (device answers but
// refuses our register map); deactivate() -> inactive.
enum class GripperLinkState : std::uint8_t {
  unconfigured, inactive, connecting, connected, reconnecting, faulted
};
enum class GripperCommand : std::uint8_t {
  vacuum_on, vacuum_off, blow_off, open, close, refresh
};
const char* to_string(GripperTool tool);
const char* to_string(GripperLinkState state);
const char* to_string(GripperCommand command);
GripperTool parse_tool(const std::string& name);  // throws ConfigError for anything else

struct GripperIoSettings {
  GripperIoMap map;                  // device address, unit id, register map, timeout
  GripperTool tool = GripperTool::vacuum;
  double poll_interval_ms = 20;      // inputs are read this often while connected
  double backoff_initial_ms = 50;    // first reconnect wait; doubles per failed attempt
  double backoff_max_ms = 1000;
  double blow_pulse_ms = 100;        // blow_off is a pulse: blow valve on this long, then off
};
// From the cell config (the tool name is checked here); timeouts come from map.timeout_ms.
GripperIoSettings settings_from(const GripperIoMap& map);
// Throws ConfigError naming the setting; configure() calls it.
void check_settings(const GripperIoSettings& settings);
// As in config/sim-cell.yaml: register -1 or time 0 leaves the coupler's watchdog alone.
bool watchdog_enabled(const GripperIoMap& map);

struct GripperStatus {
  GripperLinkState state = GripperLinkState::unconfigured;
  GripperTool tool = GripperTool::vacuum;
  bool connected = false;
  // Inputs, valid once `inputs_valid` (first successful poll on this connection).
  bool inputs_valid = false;
  bool vacuum_ok = false;
  bool part_present = false;
  double vacuum_mbar = 0;            // below ambient
  bool open_reached = false;
  bool closed_reached = false;
  // Tube-mouth light barriers (map.input_tube_mouth, tube order; empty when not wired): the beam
  // at the last poll (true = interrupted) and the interruptions counted by the polls so far.
  std::vector<bool> mouth_interrupted;
  std::vector<std::uint64_t> mouth_passes;
  // Outputs as last written by this driver (the device keeps them across a reconnect).
  bool vacuum_commanded = false;
  bool blow_commanded = false;
  bool open_commanded = false;
  bool close_commanded = false;
  std::string last_error;            // names device and register; empty when none yet
  std::uint64_t connect_attempts = 0;
  std::uint64_t connections = 0;     // successful connects
  std::uint64_t polls = 0;           // successful input polls
  std::chrono::steady_clock::time_point updated{};
};

struct GripperResult {
  bool ok = false;
  std::string error;                 // why it failed (empty when ok)
  GripperStatus status;              // inputs read right after the command
};

class GripperIo {
 public:
  virtual ~GripperIo() = default;
  // Validates settings; throws ConfigError. Allowed when unconfigured or inactive.
  virtual void configure(const GripperIoSettings& settings) = 0;
  virtual void activate() = 0;       // starts the driver thread, which connects
  virtual void deactivate() = 0;     // stops it; outputs stay as they are on the device
  // Queued to the driver thread; the future is always satisfied (never throws).
  virtual std::future<GripperResult> submit(GripperCommand command) = 0;
  virtual GripperStatus status() const = 0;
  // submit() and wait at most `timeout`; a late answer is reported as a failure.
  GripperResult execute(GripperCommand command, std::chrono::milliseconds timeout);
};

// The Modbus TCP implementation (hal/gripper_io/modbus_gripper_io.cpp).
std::unique_ptr<GripperIo> make_modbus_gripper_io();

}  // namespace pelletcell::gripper
