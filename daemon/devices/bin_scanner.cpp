#include "daemon/devices/bin_scanner.h"

#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <thread>

#include "core/common/error.h"
#include "core/geometry/kuka.h"

namespace pelletcell::devices {
namespace {

std::int64_t monotonic_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// Poses a little beyond the sweep so that profiles at its very edges still find two neighbours.
constexpr std::int64_t kPoseMarginNs = 50'000'000;

}  // namespace

BinScanner::BinScanner(const CellConfig& config, const BinScanSettings& settings, RsiMotion& motion,
                       scanner::ProfileSource& source)
    : config_(config), settings_(settings), options_(assembly_options_from_config(config)), motion_(motion), source_(source) {
  // Set, not added: scanner.time_offset_ms is the cell's one timing calibration.
  options_.time_offset_ns = std::llround(config.scanner.time_offset_ms * 1e6) + settings.time_offset_ns;
}

RawScan BinScanner::record(int pass, bool reverse) {
  RawScan raw;
  raw.sweep = plan_bin_sweep(config_, pass, motion_.limits(), reverse);
  const double approach = settings_.approach_speed_mm_s > 0 ? settings_.approach_speed_mm_s : config_.robot.max_speed_mm_s;
  motion_.move_linear(raw.sweep.trajectory.start_pose(), approach);

  (void)source_.take_profiles();  // whatever an earlier, failed scan left behind
  source_.start_acquisition();
  struct StopAcquisition {  // on every way out, exactly once
    scanner::ProfileSource& source;
    bool stopped = false;
    void now() {
      if (!stopped) source.stop_acquisition();
      stopped = true;
    }
    ~StopAcquisition() { now(); }
  } acquisition{source_};
  if (!scanner::wait_for_state(source_, scanner::ScannerState::acquiring, settings_.acquire_wait_ms)) {
    const scanner::ScannerStatus status = source_.status();
    throw DeviceError(fmt::format("scanner not acquiring within {:g} ms: {}{}{}", settings_.acquire_wait_ms,
                                  scanner::to_string(status.state), status.last_error.empty() ? "" : ": ",
                                  status.last_error));
  }
  raw.sweep_begin_ns = monotonic_ns();
  motion_.run(raw.sweep.trajectory);
  raw.sweep_end_ns = monotonic_ns();
  std::this_thread::sleep_for(std::chrono::duration<double, std::milli>(settings_.tail_ms));
  acquisition.now();
  raw.profiles = source_.take_profiles();
  raw.flange_poses = motion_.pose_history().window(raw.sweep_begin_ns - kPoseMarginNs, raw.sweep_end_ns + kPoseMarginNs);
  if (raw.profiles.empty()) {
    const scanner::ScannerStatus status = source_.status();
    throw DeviceError(fmt::format("the scan got no profiles (scanner {}{}{})", scanner::to_string(status.state),
                                  status.last_error.empty() ? "" : ": ", status.last_error));
  }
  ++scans_;
  spdlog::info("scan pass {} ({}): {} profiles, {} flange poses over {:.2f} s", pass, raw.sweep.variant,
               raw.profiles.size(), raw.flange_poses.size(), (raw.sweep_end_ns - raw.sweep_begin_ns) * 1e-9);
  return raw;
}

cell::ScanData BinScanner::assemble(const RawScan& raw) const {
  ScanResult result = assemble_scan(raw.profiles, raw.flange_poses, options_);
  cell::ScanData data{std::move(result.cloud), std::move(result.report), {}};
  // ScanView models a laser plane perpendicular to the sweep; a tilted sensor's plane is not, and
  // a wrong view would call a shadow free floor. Leaving it out only loses "could have seen" for
  // this sweep's points (never invents it): its data still counts.
  if (raw.sweep.tilt_deg == 0) data.views.push_back(view_of(raw.sweep));
  return data;
}

ScanView BinScanner::view_of(const BinSweep& sweep) const {
  const Eigen::Vector3d along = sweep.T_base_flange_to.translation() - sweep.T_base_flange_from.translation();
  return scan_view_from_pose(sweep.T_base_flange_from * to_isometry(config_.scanner.T_flange_sensor),
                             config_.scanner.detector_p_sensor_mm, along.normalized());
}

}  // namespace pelletcell::devices
