#include "sim_hal/cell_server/cell_server.h"

#include <spdlog/spdlog.h>
#include <time.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <condition_variable>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <thread>

#include "core/common/error.h"
#include "core/geometry/kuka.h"
#include "hal/kuka_rsi/rsi_driver.h"
#include "sim_hal/camera/camera_renderer.h"
#include "sim_hal/camera/camera_stream_server.h"
#include "sim_hal/cell_server/cell_stepper.h"
#include "sim_hal/modbus/modbus_server.h"
#include "sim_hal/scanner/laser_scanner_model.h"

namespace pelletcell::sim {
namespace {

std::int64_t monotonic_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

std::int64_t thread_cpu_ns() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

void sleep_until_ns(std::int64_t t_ns) {
  timespec ts{static_cast<time_t>(t_ns / 1'000'000'000), static_cast<long>(t_ns % 1'000'000'000)};
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

std::int64_t ms_to_ns(double ms) { return static_cast<std::int64_t>(std::llround(ms * 1e6)); }

SimRobotConfig robot_config(const SimCellSettings& s) {
  const RobotSpec& robot = s.config.robot;
  SimRobotConfig c;
  c.sensor_address = s.rsi_address;
  c.sensor_port = s.rsi_port;
  c.cycle_ms = robot.cycle_ms;
  c.timeout_cycles = robot.rsi_timeout_cycles;
  c.absolute = robot.absolute_corrections;
  c.sentype = robot.sentype;
  c.start_pose = robot.rsi_start;
  c.max_correction_mm = robot.max_correction_mm;
  c.max_correction_deg = robot.max_correction_deg;
  c.realtime = s.realtime_robot;
  c.names = rsi::telegram_names_from(robot.telegram);  // the controller and the daemon agree on names
  c.return_path = rsi::return_path_from(s.config);     // the KRL program of pelletctl rsi-config
  return c;
}

ModbusServerSettings modbus_settings(const SimCellSettings& s) {
  ModbusServerSettings m;
  m.address = s.modbus_address;
  m.port = s.modbus_port;
  m.unit_id = s.config.gripper.unit_id;
  m.map = s.config.gripper;
  m.world = false;  // the inputs come from CellWorld
  m.watchdog_register = s.config.gripper.watchdog_register;
  m.watchdog_unit_ms = s.config.gripper.watchdog_unit_ms;
  return m;
}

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

// temp file in the same directory, then rename: a reader never sees half a file.
bool write_atomically(const std::string& path, const std::string& text) {
  const std::string temp = path + ".tmp";
  {
    std::ofstream out(temp, std::ios::trunc);
    if (!out) return false;
    out << text << '\n';
    out.flush();
    if (!out) return false;
  }
  std::error_code ec;
  std::filesystem::rename(temp, path, ec);
  return !ec;
}

}  // namespace

SimCellSettings settings_from(const CellConfig& config, Scene pile, std::uint64_t seed) {
  SimCellSettings s;
  s.config = config;
  s.pile = std::move(pile);
  s.seed = seed;
  s.modbus_address = config.gripper.address;
  s.modbus_port = config.gripper.port;
  s.scanner_address = config.scanner.address;
  s.scanner_port = config.scanner.port;
  s.camera_enabled = config.camera.enabled;
  s.camera_address = config.camera.address;
  s.camera_port = config.camera.port;
  s.rsi_address = config.robot.rsi_listen_address;
  s.rsi_port = config.robot.rsi_port;
  return s;
}

struct SimCellServer::Impl {
  explicit Impl(SimCellSettings s)
      : settings(std::move(s)),
        stepper(settings.pile, settings.config, settings.seed, settings.faults),
        robot(robot_config(settings)),
        modbus(modbus_settings(settings)),
        scanner(settings.config.scanner, settings.seed ^ 0x5ca11e5ca11eULL),
        T_flange_sensor(to_isometry(settings.config.scanner.T_flange_sensor)) {
    if (!(settings.world_step_ms > 0) || !(settings.truth_interval_ms > 0) || !(settings.rsi_restart_ms >= 0)) {
      throw ConfigError("pelletcell-sim: world step, truth interval must be > 0 and the RSI restart >= 0 ms");
    }
    publisher = settings.make_publisher ? settings.make_publisher(settings.scanner_address, settings.scanner_port)
                                        : make_stream_publisher(settings.scanner_address, settings.scanner_port);
    if (settings.camera_enabled) {
      camera_renderer = std::make_unique<CameraRenderer>(camera_model_from(settings.config.camera));
      camera = std::make_unique<CameraStreamServer>(settings.camera_address, settings.camera_port,
                                                    settings.config.camera.frame_rate_hz, [this] { return render_camera(); });
    }
  }

  SimCellSettings settings;
  mutable std::mutex world_mutex;  // guards stepper (and through it the world)
  CellStepper stepper;
  SimRobot robot;
  ModbusGripperServer modbus;
  LaserScannerModel scanner;  // capture thread only (after start)
  Eigen::Isometry3d T_flange_sensor;
  std::unique_ptr<ProfilePublisher> publisher;
  std::unique_ptr<CameraRenderer> camera_renderer;  // both null: the camera is not served
  std::unique_ptr<CameraStreamServer> camera;

  std::atomic<bool> running{false};
  std::mutex wake_mutex;
  std::condition_variable wake;  // ends the supervisor's waits at stop()
  std::thread world_thread, capture_thread, supervisor_thread;
  std::int64_t t0_ns = 0;

  std::atomic<std::uint64_t> world_steps{0}, step_overruns{0}, profiles_captured{0}, profiles_missed{0},
      profiles_gapped{0}, rsi_sessions{0}, truth_writes{0}, capture_cpu_ns{0};
  std::atomic<std::uint32_t> pending_gap{0};
  std::mutex fault_mutex;
  double pending_modbus_down_ms = 0;  // guarded by fault_mutex

  void world_loop();
  void capture_loop();
  void supervisor_loop();
  void apply_device_fault(const FaultSpec& fault);
  void write_truth();
  // The world as the capture thread sees it (same lock, same copy) plus the tool where the robot is.
  camera::CameraFrame render_camera() {
    CameraScene scene;
    {
      std::lock_guard lock(world_mutex);
      scene.world = stepper.scan_world();
    }
    const Eigen::Isometry3d T_base_tcp = to_isometry(robot.tcp_pose()) * to_isometry(settings.config.gripper.T_flange_tcp);
    scene.tool = tool_solids(T_base_tcp, settings.config.gripper.cup_diameter_mm);
    return camera_renderer->render(scene);
  }
  std::uint64_t next_first_ipoc(std::uint64_t last_first_ipoc, std::int64_t session_started_ns,
                                std::int64_t session_ended_ns) const;
};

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

// IPOC counts milliseconds on the controller, so a new session continues from the time now; but
// at least one RSI timeout after the last session's end, because that forward jump (while the link
// is lost) is how the daemon's RsiDriver tells a new session from a silent old one.
std::uint64_t SimCellServer::Impl::next_first_ipoc(std::uint64_t last_first_ipoc, std::int64_t session_started_ns,
                                                   std::int64_t session_ended_ns) const {
  const std::int64_t cycle = settings.config.robot.cycle_ms;
  const std::int64_t elapsed_ms = (monotonic_ns() - t0_ns) / 1'000'000;
  const std::int64_t by_time = elapsed_ms / cycle * cycle;
  const std::int64_t last_ipoc_offset =
      static_cast<std::int64_t>(last_first_ipoc - SimRobotConfig{}.first_ipoc) +
      (session_ended_ns - session_started_ns) / 1'000'000;
  const std::int64_t after_timeout = last_ipoc_offset + (settings.config.robot.rsi_timeout_cycles + 2) * cycle;
  return SimRobotConfig{}.first_ipoc + static_cast<std::uint64_t>(std::max(by_time, after_timeout) / cycle * cycle);
}

void SimCellServer::Impl::supervisor_loop() {
  bool robot_running = true;
  std::int64_t robot_stopped_ns = 0;
  std::int64_t robot_started_ns = t0_ns;
  std::uint64_t session_first_ipoc = SimRobotConfig{}.first_ipoc;
  std::int64_t modbus_up_at_ns = 0;  // 0: up
  std::size_t modbus_clients = 0;
  const std::int64_t truth_period = ms_to_ns(settings.truth_interval_ms);
  std::int64_t next_truth = monotonic_ns() + truth_period;
  while (running.load()) {
    {
      std::unique_lock lock(wake_mutex);
      wake.wait_for(lock, std::chrono::milliseconds(10));
    }
    if (!running.load()) break;
    const std::int64_t now = monotonic_ns();

    if (robot_running && !robot.running()) {
      const SimRobotCounters c = robot.counters();
      spdlog::info("rsi: session ended ({}) after {} cycles, {} good replies; next in {} ms", to_string(c.stop_reason),
                   c.cycles, c.good_replies, settings.rsi_restart_ms);
      if (c.stop_reason == SimStopReason::correction_limit) {
        const auto& f = c.trip_from;
        const auto& t = c.trip_to;
        spdlog::warn("rsi: the tripping step: {:.3f} mm, {:.3f} deg; correction {:.3f} {:.3f} {:.3f} {:.3f} {:.3f} {:.3f} "
                     "-> {:.3f} {:.3f} {:.3f} {:.3f} {:.3f} {:.3f}", c.trip_step_mm, c.trip_turn_deg, f[0], f[1], f[2],
                     f[3], f[4], f[5], t[0], t[1], t[2], t[3], t[4], t[5]);
      }
      robot_running = false;
      robot_stopped_ns = now;
    }
    if (!robot_running && now - robot_stopped_ns >= ms_to_ns(settings.rsi_restart_ms)) {
      // The KRL loop first takes the way back to robot.rsi_start, then switches RSI on there.
      const KukaFrame at = robot.tcp_pose();
      const std::uint64_t ipoc = next_first_ipoc(session_first_ipoc, robot_started_ns, robot_stopped_ns);
      robot.start(ipoc);
      session_first_ipoc = ipoc;
      robot_started_ns = now;
      rsi_sessions.fetch_add(1);
      robot_running = true;
      spdlog::info("rsi: session started: the way back from ({:.3f}, {:.3f}, {:.3f}, {:.3f}, {:.3f}, {:.3f}) to "
                   "robot.rsi_start, then RSI_ON (IPOC from {})", at.x_mm, at.y_mm, at.z_mm, at.a_deg, at.b_deg,
                   at.c_deg, ipoc);
    }

    double down_ms = 0;
    {
      std::lock_guard lock(fault_mutex);
      std::swap(down_ms, pending_modbus_down_ms);
    }
    if (down_ms > 0) {
      if (modbus.running()) modbus.stop();
      modbus_up_at_ns = std::max(modbus_up_at_ns, now + ms_to_ns(down_ms));
      spdlog::warn("modbus: server down for {} ms", down_ms);
    }
    if (modbus_up_at_ns != 0 && now >= modbus_up_at_ns) {
      try {
        modbus.start();
        modbus_up_at_ns = 0;
        spdlog::warn("modbus: server up again on port {}", modbus.port());
      } catch (const Error& e) {
        modbus_up_at_ns = now + ms_to_ns(50);
        spdlog::error("modbus: restart failed ({}), retrying", e.what());
      }
    }
    if (const std::size_t clients = modbus.clients(); clients != modbus_clients) {
      spdlog::info("modbus: {} client(s) connected (was {})", clients, modbus_clients);
      modbus_clients = clients;
    }

    if (!settings.truth_path.empty() && now >= next_truth) {
      write_truth();
      next_truth = now + truth_period;
    }
  }
}

void SimCellServer::Impl::write_truth() {
  if (settings.truth_path.empty()) return;
  std::string text;
  {
    std::lock_guard lock(world_mutex);
    text = stepper.truth_json();
  }
  if (write_atomically(settings.truth_path, text)) {
    truth_writes.fetch_add(1);
  } else {
    spdlog::error("truth: cannot write {}", settings.truth_path);
  }
}

SimCellServer::SimCellServer(SimCellSettings settings) : impl_(std::make_unique<Impl>(std::move(settings))) {}

SimCellServer::~SimCellServer() { stop(); }

void SimCellServer::start() {
  Impl& m = *impl_;
  if (m.running.load()) return;
  m.modbus.start();
  try {
    m.publisher->start();
    if (m.camera) m.camera->start();
  } catch (...) {
    m.publisher->stop();
    m.modbus.stop();
    throw;
  }
  m.t0_ns = monotonic_ns();
  m.running.store(true);
  m.robot.start();
  m.rsi_sessions.fetch_add(1);
  const KukaFrame at = m.settings.config.robot.rsi_start;
  spdlog::info("rsi: session started at IPOC {} from ({:.3f}, {:.3f}, {:.3f}, {:.3f}, {:.3f}, {:.3f}), sending to {}:{}",
               SimRobotConfig{}.first_ipoc, at.x_mm, at.y_mm, at.z_mm, at.a_deg, at.b_deg, at.c_deg,
               m.settings.rsi_address, m.settings.rsi_port);
  m.world_thread = std::thread([&m] { m.world_loop(); });
  m.capture_thread = std::thread([&m] { m.capture_loop(); });
  m.supervisor_thread = std::thread([&m] { m.supervisor_loop(); });
}

void SimCellServer::stop() {
  Impl& m = *impl_;
  if (!m.running.exchange(false)) return;
  m.wake.notify_all();
  for (std::thread* t : {&m.supervisor_thread, &m.capture_thread, &m.world_thread})
    if (t->joinable()) t->join();
  if (m.camera) {  // first: its renders read the robot and the world
    m.camera->stop();
    spdlog::info("camera: {} frames rendered, {} sent", m.camera->frames_rendered(), m.camera->frames_sent());
  }
  m.robot.stop();
  m.modbus.stop();
  m.publisher->stop();
  m.write_truth();
  spdlog::info("pelletcell-sim: stopped after {} world steps", m.world_steps.load());
}

std::uint16_t SimCellServer::modbus_port() const { return impl_->modbus.port(); }
std::uint16_t SimCellServer::scanner_port() const { return impl_->publisher->port(); }
std::uint16_t SimCellServer::camera_port() const { return impl_->camera ? impl_->camera->port() : 0; }

std::string SimCellServer::ready_line() const {
  const SimCellSettings& s = impl_->settings;
  return "READY rsi=" + s.rsi_address + ":" + std::to_string(s.rsi_port) + " modbus=" + s.modbus_address + ":" +
         std::to_string(modbus_port()) + " scanner=" + s.scanner_address + ":" + std::to_string(scanner_port()) +
         (impl_->camera ? " camera=" + s.camera_address + ":" + std::to_string(camera_port()) : "");
}

std::string SimCellServer::truth_json() const {
  std::lock_guard lock(impl_->world_mutex);
  return impl_->stepper.truth_json();
}

std::string SimCellServer::snapshot_json() const {
  std::lock_guard lock(impl_->world_mutex);
  return impl_->stepper.world().snapshot_json();
}

void SimCellServer::inspect(const std::function<void(const CellWorld&)>& reader) const {
  std::lock_guard lock(impl_->world_mutex);
  reader(impl_->stepper.world());
}

SimCellStats SimCellServer::stats() const {
  const Impl& m = *impl_;
  SimCellStats s;
  s.world_steps = m.world_steps.load();
  s.step_overruns = m.step_overruns.load();
  s.profiles_captured = m.profiles_captured.load();
  s.profiles_missed = m.profiles_missed.load();
  s.profiles_gapped = m.profiles_gapped.load();
  s.profiles_published = m.publisher->published();
  s.profiles_dropped = m.publisher->dropped();
  s.capture_cpu_us_mean = s.profiles_captured ? static_cast<double>(m.capture_cpu_ns.load()) * 1e-3 /
                                                    static_cast<double>(s.profiles_captured)
                                              : 0;
  s.rsi_sessions = m.rsi_sessions.load();
  s.truth_writes = m.truth_writes.load();
  {
    std::lock_guard lock(m.world_mutex);
    s.rejected_steps = m.stepper.rejected_steps();
    s.faults_applied = m.stepper.faults_applied();
  }
  return s;
}

SimRobotCounters SimCellServer::robot_counters() const { return impl_->robot.counters(); }
KukaFrame SimCellServer::flange_pose() const { return impl_->robot.tcp_pose(); }

}  // namespace pelletcell::sim
