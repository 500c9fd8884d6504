// SimCellServer built, started, stopped and read: the settings from the cell file, the robot and
// Modbus server set up from them, the threads started and joined, the counters gathered. What the
// threads do: world_threads.cpp and supervisor.cpp.
#include "sim_hal/cell_server/cell_server.h"

#include <spdlog/spdlog.h>

#include "core/common/error.h"
#include "core/geometry/kuka.h"
#include "hal/kuka_rsi/rsi_driver.h"
#include "sim_hal/cell_server/cell_server_impl.h"

namespace pelletcell::sim {
namespace server_detail {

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

}  // namespace server_detail

using server_detail::modbus_settings;
using server_detail::monotonic_ns;
using server_detail::robot_config;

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

SimCellServer::Impl::Impl(SimCellSettings s)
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
