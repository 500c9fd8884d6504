#include "daemon/devices/real_cell_devices.h"

#include <spdlog/spdlog.h>

#include <chrono>
#include <thread>

#include "core/common/error.h"
#include "core/geometry/kuka.h"

namespace pelletcell::devices {

const char* to_string(DevicesState state) {
  switch (state) {
    case DevicesState::unconfigured: return "unconfigured";
    case DevicesState::inactive: return "inactive";
    case DevicesState::active: return "active";
  }
  return "?";
}

namespace {
std::string frame_text(const KukaFrame& f) {
  return fmt::format("X {:.1f} Y {:.1f} Z {:.1f} A {:.1f} B {:.1f} C {:.1f}", f.x_mm, f.y_mm, f.z_mm, f.a_deg, f.b_deg,
                     f.c_deg);
}
}  // namespace

RealCellDevices::RealCellDevices() = default;
RealCellDevices::~RealCellDevices() { deactivate(); }

void RealCellDevices::configure(const CellConfig& config, const DevicesOptions& options) {
  if (state_ == DevicesState::active) throw Error("devices: configure() while active");
  config_ = config;
  T_flange_tcp_ = to_isometry(config.gripper.T_flange_tcp);

  RsiMotionSettings rsi;
  rsi.robot = config.robot;
  rsi.driver = rsi::settings_from(config.robot);  // the threads' CPUs, spin and standby too
  rsi.driver.realtime = options.realtime;
  rsi.goal_tolerance_mm = options.goal_tolerance_mm;
  rsi.goal_tolerance_deg = options.goal_tolerance_deg;
  rsi.robot_wait_s = options.robot_wait_s;
  rsi.cycle_probe = options.rsi_cycle_probe;
  auto motion = std::make_unique<RsiMotion>();
  motion->configure(rsi);

  auto gripper = std::make_unique<GripperLink>(options.make_gripper_io ? options.make_gripper_io() : nullptr);
  gripper->configure(gripper::settings_from(config.gripper));

  const scanner::ProfileSourceSettings source_settings = scanner::settings_from(config.scanner);
  std::unique_ptr<scanner::ProfileSource> source = options.make_profile_source
                                                       ? options.make_profile_source(source_settings)
                                                       : scanner::make_profile_source(source_settings);
  if (!source) throw ConfigError("devices: no profile source for scanner.driver '" + config.scanner.driver + "'");

  BinScanSettings scan;
  scan.time_offset_ns = static_cast<std::int64_t>(options.scan_time_offset_ms * 1e6);
  auto bin_scanner = std::make_unique<BinScanner>(config, scan, *motion, *source);

  scanner_.reset();  // refers to the old motion and source
  motion_ = std::move(motion);
  gripper_ = std::move(gripper);
  source_ = std::move(source);
  scanner_ = std::move(bin_scanner);
  state_ = DevicesState::inactive;
}

void RealCellDevices::activate() {
  if (state_ == DevicesState::unconfigured) throw Error("devices: activate() before configure()");
  if (state_ == DevicesState::active) return;
  motion_->activate();
  gripper_->activate();
  source_->activate();
  state_ = DevicesState::active;
  spdlog::info("devices: RSI on port {}, gripper {}:{}, scanner {} {}:{}", motion_->bound_port(), config_.gripper.address,
               config_.gripper.port, config_.scanner.driver, config_.scanner.address, config_.scanner.port);
}

void RealCellDevices::deactivate() {
  if (state_ != DevicesState::active) return;
  state_ = DevicesState::inactive;
  motion_->deactivate();
  source_->deactivate();
  gripper_->deactivate();  // outputs stay as they are: a held part stays held
}

DevicesStatus RealCellDevices::status() const {
  DevicesStatus status;
  status.state = state_;
  if (status.state == DevicesState::unconfigured) return status;
  status.rsi = motion_->status();
  status.gripper = gripper_->status();
  status.scanner = source_->status();
  status.scans = scanner_->scans();
  if (const auto pose = motion_->latest_flange_pose()) {
    status.flange_pose = to_kuka(pose->T);
    status.tcp_pose = to_kuka(pose->T * T_flange_tcp_);
  }
  return status;
}

std::uint16_t RealCellDevices::rsi_port() const { return motion_ ? motion_->bound_port() : 0; }

void RealCellDevices::require_active(const char* what) const {
  if (state_ != DevicesState::active) {
    throw DeviceError(std::string(what) + ": the devices are " + to_string(state_.load()) + ", not active");
  }
}

void RealCellDevices::move_linear(const Eigen::Isometry3d& T_base_tcp_goal, double speed_mm_s) {
  require_active("move_linear");
  const Eigen::Isometry3d T_base_flange_goal = T_base_tcp_goal * T_flange_tcp_.inverse();
  try {
    motion_->move_linear(T_base_flange_goal, speed_mm_s);
  } catch (const LimitError& e) {
    // The limits are on the flange: name both poses, or a cup goal inside the box is a riddle.
    throw LimitError(std::string(e.what()) + " (cup goal " + frame_text(to_kuka(T_base_tcp_goal)) + " = flange " +
                     frame_text(to_kuka(T_base_flange_goal)) + ")");
  }
}

Eigen::Isometry3d RealCellDevices::tcp_pose() {
  require_active("tcp_pose");
  const auto pose = motion_->latest_flange_pose();
  if (!pose) throw DeviceError("tcp_pose: no robot pose yet (no RSI telegram received)");
  return pose->T * T_flange_tcp_;
}

void RealCellDevices::stop_motion() noexcept {
  if (motion_) motion_->stop_motion();
}

cell::ScanData RealCellDevices::scan_bin(int pass) {
  require_active("scan_bin");
  return scanner_->scan(pass);
}

cell::GripperReading RealCellDevices::set_vacuum(bool on) {
  require_active("set_vacuum");
  return gripper_->set_vacuum(on);
}

cell::GripperReading RealCellDevices::blow_off() {
  require_active("blow_off");
  return gripper_->blow_off();
}

cell::GripperReading RealCellDevices::gripper() {
  if (state_ == DevicesState::unconfigured) return {};
  return gripper_->reading();
}

bool RealCellDevices::wait_vacuum_ok(double timeout_ms) {
  require_active("wait_vacuum_ok");
  return gripper_->wait_vacuum_ok(timeout_ms);
}

std::int64_t RealCellDevices::now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

void RealCellDevices::sleep_ms(double ms) {
  if (ms > 0) std::this_thread::sleep_for(std::chrono::duration<double, std::milli>(ms));
}

RsiMotion& RealCellDevices::motion() {
  if (!motion_) throw DeviceError("devices: not configured");
  return *motion_;
}

BinScanner& RealCellDevices::scanner() {
  if (!scanner_) throw DeviceError("devices: not configured");
  return *scanner_;
}

std::unique_ptr<RealCellDevices> make_cell_devices(const CellConfig& config, const DevicesOptions& options) {
  auto devices = std::make_unique<RealCellDevices>();
  devices->configure(config, options);
  if (options.activate) devices->activate();
  return devices;
}

}  // namespace pelletcell::devices
