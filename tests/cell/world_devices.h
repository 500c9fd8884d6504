#pragma once
// A CellDevices fake over the simulated world (sim_hal/cell CellWorld) with virtual time: every
// move steps the world every 4 ms along the straight path at the commanded speed (rotation at
// the robot's angular limit), scan_bin runs the simulated scanner (sim_hal/scan) over the pile
// as it is now and assembles the cloud, the gripper reads the world's vacuum switch. Fault
// hooks: a DeviceError on the N-th move, a dead gripper, a callback before each move.
#include <Eigen/Geometry>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/cell/cell_devices.h"
#include "core/config/cell_config.h"
#include "sim_hal/cell/cell_world.h"
#include "sim_hal/world/scene.h"

namespace pelletcell::cell::testing {

// Scans depend only on the pile and the pass: tests that replay runs share them.
struct ScanCache {
  std::map<std::string, ScanData> scans;
  int hits = 0, misses = 0;
};

class WorldCellDevices : public CellDevices {
 public:
  WorldCellDevices(const CellConfig& config, sim::Scene pile, std::uint64_t seed,
                   std::shared_ptr<ScanCache> cache = nullptr);

  void move_linear(const Eigen::Isometry3d& T_base_tcp_goal, double speed_mm_s) override;
  Eigen::Isometry3d tcp_pose() override { return pose_; }
  void stop_motion() noexcept override { stop_ = true; ++stops; }
  ScanData scan_bin(int pass) override;
  GripperReading set_vacuum(bool on) override;
  GripperReading blow_off() override;
  GripperReading gripper() override;
  bool wait_vacuum_ok(double timeout_ms) override;
  std::int64_t now_ns() override { return t_ns_; }
  void sleep_ms(double ms) override { hold(ms); }

  sim::CellWorld& world() { return world_; }
  bool vacuum_on() const { return vacuum_on_; }
  const std::vector<sim::WorldEvent>& events() const { return events_; }
  int count(sim::WorldEventKind kind) const;
  int inserted_in_tubes() const;  // pellets in all tubes (world truth)
  // Per release: the pellet centre's horizontal distance from the nearest tube axis (world truth).
  const std::vector<double>& release_offsets_mm() const { return release_offsets_mm_; }

  // Hooks.
  std::function<void(WorldCellDevices&)> before_move;  // at the start of every move
  std::optional<int> fail_on_move;                     // DeviceError at that move number (1-based)
  bool gripper_connected = true;
  int moves = 0, scans = 0, stops = 0;
  double scan_speed_mm_s = 250;

 private:
  void hold(double ms);
  void step_to(const Eigen::Isometry3d& T_base_tcp);
  void require_gripper() const;
  void record_release(const Cylinder& pellet);

  CellConfig config_;
  sim::CellWorld world_;
  std::shared_ptr<ScanCache> cache_;
  Eigen::Isometry3d pose_;
  std::int64_t t_ns_ = 1'000'000'000;
  bool vacuum_on_ = false, blow_ = false;
  bool stop_ = false;
  std::vector<sim::WorldEvent> events_;
  std::vector<double> release_offsets_mm_;
  std::vector<bool> mouth_before_;            // beam per tube at the last step
  std::vector<std::uint64_t> mouth_passes_;   // rising edges per tube
};

// The simulated cell's config (config/sim-cell.yaml, with robot.max_correction_angle 100 so a
// mantle pick can be turned upright) and a small settled pile.
CellConfig sim_cell_config();
sim::Scene small_pile(const CellConfig& config, int pellets, std::uint64_t seed);

}  // namespace pelletcell::cell::testing
