#pragma once
// Drives a CellStepper the way the world thread does (every 2 ms, flange poses), for scripted
// picks without threads: cup poses are turned into flange poses with the cell's T_flange_tcp.
#include <Eigen/Geometry>
#include <algorithm>
#include <vector>

#include "core/config/config_loader.h"
#include "core/geometry/kuka.h"
#include "sim_hal/cell_server/cell_stepper.h"
#include "tests/sim_cell/world_fixture.h"

namespace pelletcell::sim::testing {

inline CellConfig sim_cell_config() { return load_cell_config(PELLETCELL_SOURCE_DIR "/config/sim-cell.yaml"); }

struct StepperScript {
  StepperScript(CellStepper& s, const CellConfig& config)
      : stepper(s), T_flange_tcp(to_isometry(config.gripper.T_flange_tcp)) {}
  CellStepper& stepper;
  Eigen::Isometry3d T_flange_tcp;
  std::int64_t t_ns = 0;
  Eigen::Isometry3d cup = Eigen::Isometry3d::Identity();
  std::vector<StepOutcome> outcomes;
  static constexpr std::int64_t kStepNs = 2'000'000;

  void step(const Eigen::Isometry3d& T_base_tcp, bool vacuum, bool blow = false) {
    t_ns += kStepNs;
    outcomes.push_back(stepper.step(t_ns, T_base_tcp * T_flange_tcp.inverse(), vacuum, blow));
  }
  void move(const Eigen::Isometry3d& to, double ms, bool vacuum) {
    const Eigen::Isometry3d from = cup;
    const int steps = std::max(1, static_cast<int>(ms / 2.0));
    for (int i = 1; i <= steps; ++i) {
      const double s = static_cast<double>(i) / steps;
      Eigen::Isometry3d T = to;
      T.translation() = (1 - s) * from.translation() + s * to.translation();
      step(T, vacuum);
    }
    cup = to;
  }
  void hold(double ms, bool vacuum) { move(cup, ms, vacuum); }
};

}  // namespace pelletcell::sim::testing
