// CellWorld::snapshot_json: the whole state that decides the world's future, for determinism
// checks (two runs compare equal as text) and the simulator's tests. nlohmann prints doubles in
// their shortest round-trip form, so equal text means bit-equal numbers.
#include <nlohmann/json.hpp>

#include "sim_hal/cell/cell_world.h"

namespace pelletcell::sim {
namespace {

nlohmann::json optional_id(const std::optional<int>& id) { return id ? nlohmann::json(*id) : nlohmann::json(); }

nlohmann::json matrix_rows(const Eigen::Isometry3d& T) {
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 3; ++r) {
    nlohmann::json row = nlohmann::json::array();
    for (int c = 0; c < 4; ++c) row.push_back(T.matrix()(r, c));
    rows.push_back(row);
  }
  return rows;
}

}  // namespace

std::string CellWorld::snapshot_json() const {
  nlohmann::ordered_json j;
  j["seed"] = seed_;
  j["rng_draws"] = rng_draws_;
  j["t_ns"] = t_ns_ ? nlohmann::ordered_json(*t_ns_) : nlohmann::ordered_json();
  j["vacuum_mbar"] = vacuum_mbar_;
  j["sealed_pellet"] = optional_id(sealed_on_);
  j["held_pellet"] = optional_id(held_);
  j["T_tcp_pellet"] = matrix_rows(T_tcp_pellet_);
  j["T_base_tcp"] = matrix_rows(T_base_tcp_last_);
  nlohmann::ordered_json tubes = nlohmann::ordered_json::array();
  for (const TubeState& t : tubes_) {
    nlohmann::ordered_json tube;
    tube["contents"] = t.contents;
    tube["jammed_pellet"] = optional_id(t.jammed_pellet);
    tube["beam_from_ns"] = t.beam_from_ns;
    tube["beam_until_ns"] = t.beam_until_ns;
    tubes.push_back(tube);
  }
  j["tubes"] = tubes;
  j["lost"] = lost_;
  j["leak_from_ns"] = leak_from_ns_ ? nlohmann::ordered_json(*leak_from_ns_) : nlohmann::ordered_json();
  j["leak_residual_mbar"] = leak_residual_mbar_;
  j["slip_at_ns"] = slip_at_ns_ ? nlohmann::ordered_json(*slip_at_ns_) : nlohmann::ordered_json();
  j["jam_tube"] = optional_id(jam_tube_);
  j["events_emitted"] = events_emitted_;
  j["pile"] = nlohmann::ordered_json::parse(scene_to_json(pile()));
  return j.dump();
}

}  // namespace pelletcell::sim
