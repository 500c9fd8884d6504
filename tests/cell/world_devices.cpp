// The world-backed CellDevices fake (see world_devices.h).
#include "world_devices.h"

#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>

#include "core/common/error.h"
#include "core/config/config_loader.h"
#include "core/geometry/kuka.h"
#include "core/motion/bin_sweep.h"
#include "core/scan/scan_assembly.h"
#include "sim_hal/scan/simulated_scan.h"
#include "sim_hal/sweep/sweep.h"
#include "sim_hal/world/pile.h"

namespace pelletcell::cell::testing {
namespace {

constexpr std::int64_t kCycleNs = 4'000'000;
constexpr double kBlowPulseMs = 100;

std::string pile_key(const sim::Scene& pile, int pass) {
  std::ostringstream key;
  key.precision(17);
  key << pass;
  for (const sim::PelletTruth& p : pile.pellets) {
    key << '|' << p.id << ':' << p.pose.center_mm.transpose() << ':' << p.pose.axis.transpose();
  }
  return key.str();
}

// The sweep of a pass exactly as daemon/devices plans it (core/motion/bin_sweep.h: straight down,
// or tilted about the laser line so the walls shadow other strips), started one acceleration
// ramp earlier so the sim's trapezoid reaches the constant part where the plan does.
sim::SweepPlan sweep_for_pass(const CellConfig& config, int pass, double speed_mm_s) {
  // The line does not depend on the speed; the run-up the daemon needs at the configured speed
  // fits the workspace, a faster test sweep's need not (the fake has no workspace to respect).
  const BinSweep sweep = plan_bin_sweep(config, pass, CartesianLimits::from(config.robot));
  sim::SweepPlan plan = sim::sweep_over_bin(config, speed_mm_s, config.scanner.profile_rate_hz);
  const Eigen::Vector3d along = sweep.T_base_flange_to.translation() - sweep.T_base_flange_from.translation();
  const double ramp_mm = speed_mm_s * speed_mm_s / (2 * plan.accel_mm_s2);
  plan.direction_base = along.normalized();
  plan.T_base_flange_start = sweep.T_base_flange_from;
  plan.T_base_flange_start.translation() -= ramp_mm * plan.direction_base;
  plan.length_mm = along.norm() + 2 * ramp_mm;
  return plan;
}

// The world records a picked pellet where the seal broke during the lift, up to the seal's
// position tolerance (1 mm) off the cup; a real cup pulls the part against its lip. With 1 mm a
// mantle-held pellet turned upright sits 1 mm off the tube axis and jams (0.3 mm fit), so the
// fake seals within 0.25 mm: the cup must reach the face that closely, and the part is held there.
sim::CellWorldOptions world_options(const CellConfig& config) {
  sim::CellWorldOptions options = sim::cell_world_options(config);
  options.seal_position_tol_mm = 0.25;
  return options;
}

}  // namespace

CellConfig sim_cell_config() {
  CellConfig config = load_cell_config(PELLETCELL_SOURCE_DIR "/config/sim-cell.yaml");
  // A mantle-held pellet is put upright with the cup horizontal, 90 deg from the RSI start; the
  // file allows 100 deg; 60 would leave every lying pellet in the bin (test_cycle checks that).
  config.robot.max_correction_deg = 100;
  return config;
}

sim::Scene small_pile(const CellConfig& config, int pellets, std::uint64_t seed) {
  sim::PileOptions options;
  options.pellets = pellets;
  options.seed = seed;
  options.upright_fraction = 0.3;
  return sim::generate_pile(options, config.pellet, config.bin, config.classification);
}

WorldCellDevices::WorldCellDevices(const CellConfig& config, sim::Scene pile, std::uint64_t seed,
                                   std::shared_ptr<ScanCache> cache)
    : config_(config),
      world_(std::move(pile), config, world_options(config), seed),
      cache_(cache ? std::move(cache) : std::make_shared<ScanCache>()),
      pose_(to_isometry(config.robot.home) * to_isometry(config.gripper.T_flange_tcp)) {
  world_.step(t_ns_, pose_, false, false);
  mouth_before_.assign(static_cast<std::size_t>(world_.tube_count()), false);
  mouth_passes_.assign(static_cast<std::size_t>(world_.tube_count()), 0);
}

void WorldCellDevices::step_to(const Eigen::Isometry3d& T_base_tcp) {
  t_ns_ += kCycleNs;
  pose_ = T_base_tcp;
  const std::optional<Cylinder> held_before = world_.held_pose();
  world_.step(t_ns_, pose_, vacuum_on_, blow_);
  for (sim::WorldEvent& e : world_.drain_events()) {
    if (e.kind == sim::WorldEventKind::released && held_before) record_release(*held_before);
    events_.push_back(std::move(e));
  }
  // The coupler's view of the mouth barriers, as the gripper driver counts them at every poll.
  for (int k = 0; k < world_.tube_count(); ++k) {
    const auto i = static_cast<std::size_t>(k);
    const bool now = world_.mouth_beam_interrupted(k);
    if (now && !mouth_before_[i]) ++mouth_passes_[i];
    mouth_before_[i] = now;
  }
}

// Lateral offset of the released pellet's centre from the nearest mouth axis (world truth).
void WorldCellDevices::record_release(const Cylinder& pellet) {
  double best = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector3d& mouth : config_.tubes.mouths_base_mm) {
    best = std::min(best, (pellet.center_mm - mouth).head<2>().norm());
  }
  release_offsets_mm_.push_back(best);
}

void WorldCellDevices::hold(double ms) {
  const int cycles = std::max(1, static_cast<int>(std::ceil(ms * 1e6 / kCycleNs)));
  for (int i = 0; i < cycles; ++i) step_to(pose_);
}

void WorldCellDevices::move_linear(const Eigen::Isometry3d& goal, double speed_mm_s) {
  ++moves;
  stop_ = false;
  if (before_move) before_move(*this);
  if (fail_on_move && moves == *fail_on_move) throw DeviceError("simulated link loss on move " + std::to_string(moves));
  if (!(speed_mm_s > 0)) throw LimitError("speed must be > 0");
  const Eigen::Isometry3d from = pose_;
  const double distance = (goal.translation() - from.translation()).norm();
  const Eigen::Quaterniond q_from(from.linear()), q_to(goal.linear());
  const double angle_deg = q_from.angularDistance(q_to) * 180.0 / std::numbers::pi;
  const double seconds = std::max(distance / std::min(speed_mm_s, config_.robot.max_speed_mm_s),
                                  angle_deg / config_.robot.max_angular_speed_deg_s);
  const int cycles = std::max(1, static_cast<int>(std::ceil(seconds * 1e9 / kCycleNs)));
  for (int i = 1; i <= cycles; ++i) {
    if (stop_) throw MotionInterrupted("stop_motion during a move");
    const double s = static_cast<double>(i) / cycles;
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = q_from.slerp(s, q_to).normalized().toRotationMatrix();
    T.translation() = (1 - s) * from.translation() + s * goal.translation();
    step_to(T);
  }
  pose_ = goal;
}

ScanData WorldCellDevices::scan_bin(int pass) {
  ++scans;
  const sim::SweepPlan plan = sweep_for_pass(config_, pass, scan_speed_mm_s);
  const Eigen::Isometry3d T_flange_tcp = to_isometry(config_.gripper.T_flange_tcp);
  move_linear(plan.T_base_flange_start * T_flange_tcp, 0.8 * config_.robot.max_speed_mm_s);

  const std::string key = pile_key(world_.pile(), pass);
  auto cached = cache_->scans.find(key);
  if (cached == cache_->scans.end()) {
    ++cache_->misses;
    sim::SweepPlan seeded = plan;
    seeded.seed = 1 + static_cast<std::uint64_t>(pass);
    const ScanWorld scan_world{sim::pellet_cylinders(world_.pile()), world_.pile().bin};
    const sim::SimulatedScan scan = sim::simulate_scan(config_, scan_world, seeded, seeded.seed);
    AssemblyOptions options = assembly_options_from_config(config_);
    options.time_offset_ns = sim::calibrated_time_offset_ns(scan, options.clock);
    ScanResult result = assemble_scan(scan.profiles, scan.sweep.flange_poses, options);
    ScanData data{std::move(result.cloud), std::move(result.report), {}};
    // As daemon/devices: only an untilted sweep is a view the detector models exactly.
    if (pass == 0) {
      data.views.push_back(scan_view_from_pose(plan.T_base_flange_start * to_isometry(config_.scanner.T_flange_sensor),
                                               config_.scanner.detector_p_sensor_mm, plan.direction_base));
    }
    cached = cache_->scans.emplace(key, std::move(data)).first;
  } else {
    ++cache_->hits;
  }
  // The sweep itself, so the world sees the tool pass over the pile.
  const sim::SweepMotion motion(plan);
  for (std::int64_t t = plan.start_host_ns; t <= motion.end_ns(); t += kCycleNs) {
    step_to(motion.T_base_flange_at(t) * T_flange_tcp);
  }
  return cached->second;
}

void WorldCellDevices::require_gripper() const {
  if (!gripper_connected) throw DeviceError("gripper unreachable (simulated)");
}

GripperReading WorldCellDevices::set_vacuum(bool on) {
  require_gripper();
  vacuum_on_ = on;
  step_to(pose_);
  return gripper();
}

GripperReading WorldCellDevices::blow_off() {
  require_gripper();
  blow_ = true;
  hold(kBlowPulseMs);
  blow_ = false;
  step_to(pose_);
  return gripper();
}

GripperReading WorldCellDevices::gripper() {
  GripperReading g;
  g.connected = gripper_connected;
  if (!gripper_connected) return g;
  g.vacuum_ok = world_.vacuum_ok();
  g.part_present = world_.part_present();
  g.vacuum_mbar = world_.vacuum_mbar();
  if (!config_.gripper.input_tube_mouth.empty()) {
    g.mouth_interrupted = mouth_before_;
    g.mouth_passes = mouth_passes_;
  }
  return g;
}

bool WorldCellDevices::wait_vacuum_ok(double timeout_ms) {
  require_gripper();
  for (double waited = 0; waited < timeout_ms; waited += 4) {
    if (world_.vacuum_ok()) return true;
    step_to(pose_);
  }
  return world_.vacuum_ok();
}

int WorldCellDevices::count(sim::WorldEventKind kind) const {
  int n = 0;
  for (const sim::WorldEvent& e : events_) n += e.kind == kind;
  return n;
}

int WorldCellDevices::inserted_in_tubes() const {
  int n = 0;
  for (int i = 0; i < world_.tube_count(); ++i) n += static_cast<int>(world_.tube(i).contents.size());
  return n;
}

}  // namespace pelletcell::cell::testing
