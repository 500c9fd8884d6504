#pragma once
// The simulated cell's world step without threads or clock: the robot's flange pose times
// T_flange_tcp and the valve coils go into CellWorld; out come the gripper inputs, the world's
// events, and the faults of the script that fall due (world faults, leak and slip, are applied
// here; device faults are handed to the caller). Same pile, seed, fault script and step inputs
// give the same world (snapshot_json) and the same truth: the determinism the tests check.
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/config/cell_config.h"
#include "sim_hal/cell/cell_world.h"
#include "sim_hal/cell_server/fault_script.h"
#include "sim_hal/scanner/laser_scanner_model.h"
#include "sim_hal/world/scene.h"

namespace pelletcell::sim {

struct GripperInputsNow {
  bool vacuum_ok = false;
  bool part_present = false;
  double vacuum_mbar = 0;
  std::vector<bool> mouth_interrupted;  // per tube: its mouth light barrier (CellWorld::mouth_beam_interrupted)
};

struct StepOutcome {
  bool accepted = false;              // CellWorld took the step (finite rigid pose, time not back)
  GripperInputsNow inputs;
  std::vector<WorldEvent> events;     // drained from the world, oldest first
  std::vector<FaultSpec> applied;     // every fault that fell due in this step, in script order
  std::vector<FaultSpec> device_faults;  // of those, the ones the caller applies (rsi, modbus, scanner)
  bool pile_changed = false;          // a pellet left, entered or moved in the bin
};

inline constexpr std::size_t kWorldEventKinds = 11;  // WorldEventKind::sealed .. slipped

class CellStepper {
 public:
  // Throws ConfigError (via CellWorld) for a cell that cannot be simulated.
  CellStepper(Scene pile, const CellConfig& config, std::uint64_t seed, std::vector<FaultSpec> faults);

  // t_ns: time since the simulated cell started (monotonic, >= 0).
  StepOutcome step(std::int64_t t_ns, const Eigen::Isometry3d& T_base_flange, bool vacuum_on, bool blow_off);

  const CellWorld& world() const { return world_; }
  CellWorld& world() { return world_; }
  int pellets_initial() const { return pellets_initial_; }
  std::uint64_t event_count(WorldEventKind kind) const { return event_counts_[static_cast<std::size_t>(kind)]; }
  std::uint64_t rejected_steps() const { return rejected_steps_; }
  std::size_t faults_applied() const { return faults_applied_; }

  // What the scanner sees now: the pellets in the bin and the one on the cup, in the bin.
  ScanWorld scan_world() const;

  // {"pellets_initial":N,"in_bin":n,"held":id|null,"tubes":[[ids]...],"jammed":[tube...],
  //  "lost":[ids],"events":{"sealed":k,...},"faults_applied":k,"t_s":seconds}
  std::string truth_json() const;

 private:
  void collect_due_faults(std::int64_t t_ns, const std::vector<WorldEvent>& events, StepOutcome& out);
  void apply(const FaultSpec& fault, std::int64_t t_ns, StepOutcome& out);

  CellConfig config_;
  Eigen::Isometry3d T_flange_tcp_;
  CellWorld world_;
  int pellets_initial_ = 0;
  std::vector<FaultSpec> faults_;
  std::vector<bool> fault_done_;
  std::array<std::uint64_t, kWorldEventKinds> event_counts_{};
  std::uint64_t rejected_steps_ = 0;
  std::size_t faults_applied_ = 0;
  std::int64_t t_ns_ = 0;
};

}  // namespace pelletcell::sim
