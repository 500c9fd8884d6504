// The threads of SimCellServer that read the world: the world stepped every world_step_ms with
// the robot's flange pose and the Modbus coils (its inputs set from the result, its events logged,
// its device faults passed on), the scanner capture at the sensor's rate, the camera's frames.
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <string>

#include "core/common/error.h"
#include "core/geometry/kuka.h"
#include "sim_hal/cell_server/cell_server_impl.h"

namespace pelletcell::sim {
namespace {

using server_detail::monotonic_ns;
using server_detail::ms_to_ns;
using server_detail::sleep_until_ns;
using server_detail::thread_cpu_ns;

std::string event_text(const WorldEvent& e) {
  std::string text = std::string("world: ") + to_string(e.kind) + " pellet " + std::to_string(e.pellet);
  if (e.tube >= 0) text += " tube " + std::to_string(e.tube);
  if (!e.displacement_mm.isZero()) {
    text += fmt::format(" by ({:.2f}, {:.2f}, {:.2f}) mm", e.displacement_mm.x(), e.displacement_mm.y(),
                        e.displacement_mm.z());
  }
  if (!e.detail.empty()) text += " (" + e.detail + ")";
  return text;
}

}  // namespace

void SimCellServer::Impl::world_loop() {
  const std::int64_t period = ms_to_ns(settings.world_step_ms);
  const GripperIoMap& map = settings.config.gripper;
  std::int64_t deadline = monotonic_ns();
  std::int64_t last_nudge_log_ns = 0;
  std::uint64_t nudges_unlogged = 0;
  while (running.load()) {
    deadline += period;
    sleep_until_ns(deadline);
    const std::int64_t now = monotonic_ns();
    if (now > deadline + period) {
      step_overruns.fetch_add(1);
      deadline = now;  // absolute deadlines again from here; no burst of catch-up steps
    }
    const Eigen::Isometry3d T_base_flange = to_isometry(robot.tcp_pose());
    const bool vacuum_on = modbus.coil(map.coil_vacuum_on);
    const bool blow_off = modbus.coil(map.coil_blow_off);
    StepOutcome out;
    {
      std::lock_guard lock(world_mutex);
      out = stepper.step(now - t0_ns, T_base_flange, vacuum_on, blow_off);
    }
    world_steps.fetch_add(1);
    modbus.set_discrete_input(map.input_vacuum_ok, out.inputs.vacuum_ok);
    modbus.set_discrete_input(map.input_part_present, out.inputs.part_present);
    for (std::size_t t = 0; t < map.input_tube_mouth.size() && t < out.inputs.mouth_interrupted.size(); ++t) {
      modbus.set_discrete_input(map.input_tube_mouth[t], out.inputs.mouth_interrupted[t]);
    }
    modbus.set_input_register(map.register_vacuum_mbar,
                              static_cast<std::uint16_t>(std::clamp(std::lround(out.inputs.vacuum_mbar), 0L, 65535L)));
    for (const WorldEvent& e : out.events) {
      // A tool grazing a pellet nudges it every step; one line per 200 ms says enough.
      if (e.kind == WorldEventKind::nudged) {
        ++nudges_unlogged;
        if (now - last_nudge_log_ns < 200'000'000) continue;
        spdlog::info("{} [{} nudge events since the last line]", event_text(e), nudges_unlogged);
        nudges_unlogged = 0;
        last_nudge_log_ns = now;
        continue;
      }
      spdlog::info("{}", event_text(e));
    }
    for (const FaultSpec& f : out.applied) spdlog::warn("fault: {} (line {})", describe(f), f.line);
    for (const FaultSpec& f : out.device_faults) apply_device_fault(f);
  }
}

void SimCellServer::Impl::apply_device_fault(const FaultSpec& fault) {
  switch (fault.kind) {
    case FaultKind::rsi_silence: {
      const int cycles = static_cast<int>(std::ceil(fault.arg / settings.config.robot.cycle_ms));
      robot.inject(SimFault::silence, cycles);
      break;
    }
    case FaultKind::modbus_down: {
      std::lock_guard lock(fault_mutex);
      pending_modbus_down_ms = std::max(pending_modbus_down_ms, fault.arg);
      wake.notify_all();
      break;
    }
    case FaultKind::scanner_gap: pending_gap.fetch_add(static_cast<std::uint32_t>(fault.arg)); break;
    case FaultKind::leak:
    case FaultKind::slip: break;  // applied inside the world
  }
}

// One profile per sensor period on absolute deadlines while a client streams. A slot whose time
// has passed when the thread gets there is lost like a real transfer loss: the counter and the
// sensor clock move on (skip_profiles), nothing is sent for it, and it is counted.
void SimCellServer::Impl::capture_loop() {
  const std::int64_t period = scanner.profile_period_ns();
  ScanWorld scan;
  bool was_streaming = false;
  bool captured_in_stream = false;
  std::int64_t deadline = 0;
  while (running.load()) {
    const bool streaming = publisher->streaming();
    if (streaming != was_streaming) {
      spdlog::info("scanner: client {} profiles (published {}, dropped {})", streaming ? "started" : "stopped",
                   publisher->published(), publisher->dropped());
      was_streaming = streaming;
      captured_in_stream = false;
      deadline = monotonic_ns() + period;
    }
    if (!streaming) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
      continue;
    }
    sleep_until_ns(deadline);
    const std::int64_t now = monotonic_ns();
    // Before the stream's first profile the client has no counter to see a jump against: a late
    // start only moves the first slot, and a gap that fell due while nobody streamed waits for
    // the first profile (it vanished unseen when the client started streaming after it).
    if (const auto missed = (now - deadline) / period; missed > 0) {
      if (captured_in_stream) {
        scanner.skip_profiles(static_cast<std::uint32_t>(missed));
        profiles_missed.fetch_add(static_cast<std::uint64_t>(missed));
      }
      deadline += missed * period;
    }
    if (const std::uint32_t gap = captured_in_stream ? pending_gap.exchange(0) : 0; gap > 0) {
      scanner.skip_profiles(gap);
      profiles_gapped.fetch_add(gap);
      deadline += static_cast<std::int64_t>(gap) * period;
      continue;
    }
    const std::int64_t cpu_before = thread_cpu_ns();
    {
      std::lock_guard lock(world_mutex);
      scan = stepper.scan_world();  // the pile as it is now, plus the pellet on the cup
    }
    const Eigen::Isometry3d T_base_sensor = to_isometry(robot.tcp_pose()) * T_flange_sensor;
    try {
      publisher->publish(scanner.capture(scan, T_base_sensor, deadline));
      profiles_captured.fetch_add(1);
      captured_in_stream = true;
    } catch (const Error& e) {
      spdlog::error("scanner: capture failed: {}", e.what());
    }
    capture_cpu_ns.fetch_add(static_cast<std::uint64_t>(thread_cpu_ns() - cpu_before));
    deadline += period;
  }
}

camera::CameraFrame SimCellServer::Impl::render_camera() {
  CameraScene scene;
  {
    std::lock_guard lock(world_mutex);
    scene.world = stepper.scan_world();
  }
  const Eigen::Isometry3d T_base_tcp = to_isometry(robot.tcp_pose()) * to_isometry(settings.config.gripper.T_flange_tcp);
  scene.tool = tool_solids(T_base_tcp, settings.config.gripper.cup_diameter_mm);
  return camera_renderer->render(scene);
}

}  // namespace pelletcell::sim
