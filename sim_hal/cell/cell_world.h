#pragma once
// The simulated cell's world: the pile in the bin, the suction cup on the robot's tool, pellets
// held by it, and the tube rack. The simulator steps it every few ms with the robot's TCP pose and
// the gripper valve outputs; it answers what the gripper's inputs read (vacuum level, vacuum ok,
// part present) and how the pile and the tubes change. No I/O, no clock, no threads: time is the
// caller's; the same seed and the same step script give the same world (snapshot_json is equal).
// Rules, figures and limits: docs/sim-cell-world.md.
#include <Eigen/Geometry>
#include <cstdint>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "core/config/cell_config.h"
#include "sim_hal/cell/suction.h"
#include "sim_hal/world/scene.h"

namespace pelletcell::sim {

struct CellWorldOptions {
  double cup_diameter_mm = 8;          // gripper.cup_diameter
  double seal_position_tol_mm = 1.0;
  double seal_normal_tol_deg = 10;
  double mantle_sag_tol_mm = 1.6;
  double vacuum_max_mbar = 800;        // sealed on a part (below ambient)
  double vacuum_open_cup_mbar = 40;    // valve open, no seal: the generator runs against a leak
  double vacuum_ok_mbar = 600;         // gripper.vacuum_ok_mbar: the vacuum switch threshold
  double hold_mbar = 200;              // least vacuum that carries a pellet (14 g on 8 mm needs ~30)
  double vacuum_rise_tau_ms = 30;
  double vacuum_fall_tau_ms = 8;
  double blow_fall_tau_ms = 2;         // blow-off vents the cup much faster than the valve closing
  double tool_radius_mm = 10;          // gripper.tool_radius: tool body behind the cup (for nudges)
  double tool_length_mm = 80;          // gripper.tool_length
  double nudge_contact_mm = 0.3;       // overlap of tool and pellet that counts as hitting it
  double nudge_extra_mm = 0.5;         // a hit pellet is pushed clear of the tool by this much more
  double nudge_max_step_mm = 3;        // at most this far per step
  double tube_drop_height_mm = 40;     // released higher above a mouth: it bounces off, misses
  double fall_scatter_mm = 2;          // a pellet falling into the bin lands within this of below
  // Tube-mouth light barrier (docs/sim-cell-world.md): a pellet dropping in interrupts the beam
  // this long after its release, for as long as the input sees it (a ~20 ms transit stretched by
  // the amplifier's off-delay); a jammed pellet interrupts it until the jam is cleared.
  double mouth_beam_delay_ms = 15;
  double mouth_beam_pulse_ms = 150;
  double exposure_cell_mm = 0.25;      // exposure map resolution after the pile changes
};

// The options with the gripper's cup diameter and vacuum switch threshold from the cell file.
CellWorldOptions cell_world_options(const CellConfig& config);

enum class WorldEventKind {
  sealed,        // cup sealed on a pellet face (pellet)
  unsealed,      // that seal broke before a pick (pellet): the cup leaks again
  picked,        // the tool moved away with the pellet held (pellet)
  released,      // the cup let go of the held pellet (pellet, detail: why)
  inserted,      // the released pellet dropped into a tube (pellet, tube)
  jammed,        // it stuck in the tube's mouth, the tube is blocked (pellet, tube, detail)
  fell_back,     // it fell into the bin and lies on top of the pile (pellet, displacement = where)
  lost,          // it fell outside the bin and tubes (pellet)
  nudged,        // the tool or the held pellet hit a pellet in the bin and pushed it (pellet, displacement)
  leak_started,  // injected: the cup leaks from now on
  slipped,       // injected: the held pellet slipped off the cup (pellet)
};
const char* to_string(WorldEventKind kind);

struct WorldEvent {
  std::int64_t t_ns = 0;
  WorldEventKind kind = WorldEventKind::sealed;
  int pellet = -1;
  int tube = -1;
  Eigen::Vector3d displacement_mm = Eigen::Vector3d::Zero();
  std::string detail;
};

struct TubeState {
  std::vector<int> contents;            // pellet ids, first inserted first
  std::optional<int> jammed_pellet;     // stuck in the mouth: the tube takes nothing until cleared
  // The mouth beam is interrupted in [beam_from_ns, beam_until_ns) by the last pellet that went in.
  std::int64_t beam_from_ns = 0, beam_until_ns = 0;
};

class CellWorld {
 public:
  // Throws ConfigError for options or a tube rack that make no sense (non-positive times, cup
  // wider than the pellet, a tube without a bore ...).
  CellWorld(Scene pile, const CellConfig& config, CellWorldOptions options, std::uint64_t seed);

  // Advance to host time t_ns (monotonic) with the tool at T_base_tcp (cup centre at the TCP, cup
  // axis = tool z pointing out of the tool towards the part) and the valve outputs as they are now.
  // Returns false (and changes nothing) for a time before the last step, or a pose that is not
  // finite or whose rotation block is not a rotation (|R^T R - I| >= 1e-6 or a reflection).
  bool step(std::int64_t t_ns, const Eigen::Isometry3d& T_base_tcp, bool vacuum_on, bool blow_off);

  double vacuum_mbar() const { return vacuum_mbar_; }
  bool vacuum_ok() const { return vacuum_mbar_ >= options_.vacuum_ok_mbar; }
  bool part_present() const { return vacuum_ok() && (sealed_on_ || held_); }  // the switch sees a part
  std::optional<int> sealed_pellet() const { return sealed_on_; }  // sealed, still in the bin
  std::optional<int> held_pellet() const { return held_; }
  std::optional<Cylinder> held_pose() const;  // the held pellet in the base frame

  // Pellets in the bin. Exposure is recomputed here, on the first read after the pile changed
  // (~3 ms for 60 pellets), not in step(), so a nudge does not stall a 4 ms cycle.
  const Scene& pile() const;
  // The solids of the pellets in the bin and their count, without that exposure update: cheap
  // enough for the scanner's 500 Hz capture and the truth file.
  std::vector<Cylinder> pile_solids() const { return pellet_cylinders(pile_); }
  int pellets_in_bin() const { return static_cast<int>(pile_.pellets.size()); }
  int tube_count() const { return static_cast<int>(tubes_.size()); }
  const TubeState& tube(int index) const;      // throws LimitError for a bad index
  const std::vector<int>& lost_pellets() const { return lost_; }
  // The operator clears a jam; returns the pellet taken out of the mouth (it leaves the world).
  std::optional<int> clear_jam(int tube_index);
  // The tube-mouth light barrier now: a pellet passing (for mouth_beam_pulse_ms) or jammed in the
  // mouth interrupts it; a pellet that misses the tube never does. Throws LimitError for a bad index.
  bool mouth_beam_interrupted(int tube_index) const;

  // Events since the last drain, oldest first (the caller drains every cycle; they accumulate).
  std::vector<WorldEvent> drain_events();

  // Fault injection. From t_ns on the cup leaks: a sealed cup reaches only residual_mbar (below
  // hold_mbar, a held pellet drops) until clear_faults().
  void inject_leak(std::int64_t from_t_ns, double residual_mbar = 100);
  // At the first step at or after t_ns in which a pellet is held, it slips off the cup (once).
  void inject_slip(std::int64_t at_t_ns);
  void clear_faults();
  // Test hook: the next pellet caught by that tube jams in its mouth although it would fit (a burr,
  // a chip in the bore). Once; clear_faults() cancels it.
  void inject_jam(int tube_index);

  // Everything that defines the world's future, as JSON (stable order, exact doubles).
  std::string snapshot_json() const;

 private:
  struct Seal { int id; SealCheck check; };
  std::optional<Seal> find_seal(const Eigen::Isometry3d& T_base_tcp) const;
  void update_seal(const Eigen::Isometry3d& T_base_tcp, bool vacuum_on, bool blow_off);
  void integrate_vacuum(double dt_ms, bool vacuum_on, bool blow_off);
  void release(const std::string& why);
  void place_released(int id, const Cylinder& pose);
  void nudge_neighbours(const Eigen::Isometry3d& T_base_tcp);
  void push_away(PelletTruth& p, const Cylinder& hitter, double depth_mm);
  double uniform(double lo, double hi);
  void emit(WorldEventKind kind, int pellet, int tube = -1, const Eigen::Vector3d& d = Eigen::Vector3d::Zero(),
            std::string detail = {});
  PelletTruth* find_in_pile(int id);

  mutable Scene pile_;  // mutable only for the deferred exposure update in pile()
  CellConfig config_;
  CellWorldOptions options_;
  SealTolerances seal_tol_;
  std::uint64_t seed_;
  std::mt19937_64 rng_;
  std::uint64_t rng_draws_ = 0;

  std::optional<std::int64_t> t_ns_;
  double vacuum_mbar_ = 0;
  std::optional<int> sealed_on_;
  std::optional<int> held_;
  Eigen::Isometry3d T_base_tcp_last_ = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d T_tcp_pellet_ = Eigen::Isometry3d::Identity();
  std::vector<TubeState> tubes_;
  std::vector<int> lost_;
  mutable bool exposure_stale_ = false;

  std::optional<std::int64_t> leak_from_ns_;
  double leak_residual_mbar_ = 0;
  bool leak_announced_ = false;
  std::optional<std::int64_t> slip_at_ns_;
  std::optional<int> jam_tube_;

  std::vector<WorldEvent> events_;
  std::uint64_t events_emitted_ = 0;
};

}  // namespace pelletcell::sim
