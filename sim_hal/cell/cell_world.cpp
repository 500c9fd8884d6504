#include "sim_hal/cell/cell_world.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "core/common/error.h"
#include "core/geometry/kuka.h"
#include "sim_hal/cell/contact.h"
#include "sim_hal/cell/tube_fit.h"

namespace pelletcell::sim {
namespace {

Eigen::Isometry3d pellet_frame(const Cylinder& c) {
  const Eigen::Vector3d helper = std::abs(c.axis.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  const Eigen::Vector3d u = c.axis.cross(helper).normalized();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear().col(0) = u;
  T.linear().col(1) = c.axis.cross(u);
  T.linear().col(2) = c.axis;
  T.translation() = c.center_mm;
  return T;
}

void require(bool ok, const std::string& what) {
  if (!ok) throw ConfigError("cell world: " + what);
}

// A pose the world can follow: finite, and its rotation block a rotation (a robot never sends a
// shear or a reflection; accepting one would turn the cup axis into nonsense).
bool rigid_pose(const Eigen::Isometry3d& T) {
  if (!T.matrix().allFinite()) return false;
  const Eigen::Matrix3d R = T.linear();
  return (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() < 1e-6 && R.determinant() > 0;
}

std::string fixed(double v, int digits = 2) {
  char text[32];
  std::snprintf(text, sizeof text, "%.*f", digits, v);
  return text;
}

}  // namespace

CellWorldOptions cell_world_options(const CellConfig& config) {
  CellWorldOptions o;
  o.cup_diameter_mm = config.gripper.cup_diameter_mm;
  o.vacuum_ok_mbar = config.gripper.vacuum_ok_mbar;
  o.tool_radius_mm = config.gripper.tool_radius_mm;  // the planner checks the same body
  o.tool_length_mm = config.gripper.tool_length_mm;
  return o;
}

const char* to_string(WorldEventKind kind) {
  switch (kind) {
    case WorldEventKind::sealed: return "sealed";
    case WorldEventKind::unsealed: return "unsealed";
    case WorldEventKind::picked: return "picked";
    case WorldEventKind::released: return "released";
    case WorldEventKind::inserted: return "inserted";
    case WorldEventKind::jammed: return "jammed";
    case WorldEventKind::fell_back: return "fell_back";
    case WorldEventKind::lost: return "lost";
    case WorldEventKind::nudged: return "nudged";
    case WorldEventKind::leak_started: return "leak_started";
    case WorldEventKind::slipped: return "slipped";
  }
  return "unknown";
}

CellWorld::CellWorld(Scene pile, const CellConfig& config, CellWorldOptions options, std::uint64_t seed)
    : pile_(std::move(pile)), config_(config), options_(options), seed_(seed), rng_(seed) {
  const CellWorldOptions& o = options_;
  require(o.cup_diameter_mm > 0, "cup diameter must be > 0");
  require(o.seal_position_tol_mm > 0 && o.seal_normal_tol_deg > 0 && o.mantle_sag_tol_mm >= 0,
          "seal tolerances must be > 0");
  require(o.vacuum_rise_tau_ms > 0 && o.vacuum_fall_tau_ms > 0 && o.blow_fall_tau_ms > 0,
          "vacuum time constants must be > 0");
  require(o.vacuum_open_cup_mbar >= 0 && o.vacuum_open_cup_mbar < o.hold_mbar && o.hold_mbar > 0,
          "need 0 <= vacuum_open_cup_mbar < hold_mbar");
  require(o.hold_mbar <= o.vacuum_max_mbar, "hold_mbar above vacuum_max_mbar: nothing would be held");
  require(o.vacuum_ok_mbar > o.vacuum_open_cup_mbar && o.vacuum_ok_mbar <= o.vacuum_max_mbar,
          "vacuum_ok_mbar must lie between the open-cup and the sealed vacuum");
  require(o.tool_radius_mm > 0 && o.tool_length_mm > 0, "tool size must be > 0");
  require(o.nudge_contact_mm >= 0 && o.nudge_extra_mm >= 0 && o.nudge_max_step_mm > 0, "nudge sizes");
  require(o.tube_drop_height_mm >= 0 && o.fall_scatter_mm >= 0 && o.exposure_cell_mm > 0,
          "drop height, scatter and exposure cell must be >= 0");
  require(o.mouth_beam_delay_ms >= 0 && o.mouth_beam_pulse_ms > 0, "mouth beam delay >= 0 and pulse > 0");
  require(pile_.pellet.diameter_mm > 0 && pile_.pellet.length_mm > 0, "pellet size must be > 0");
  if (!config_.tubes.mouths_base_mm.empty()) {
    require(config_.tubes.inner_diameter_mm > 0, "tube inner diameter must be > 0");
    require(config_.tubes.capacity > 0, "tube capacity must be > 0");
  }
  seal_tol_ = {o.cup_diameter_mm, o.seal_position_tol_mm, o.seal_normal_tol_deg, o.mantle_sag_tol_mm};
  tubes_.resize(config_.tubes.mouths_base_mm.size());
}

bool CellWorld::step(std::int64_t t_ns, const Eigen::Isometry3d& T_base_tcp, bool vacuum_on, bool blow_off) {
  if (!rigid_pose(T_base_tcp) || (t_ns_ && t_ns < *t_ns_)) return false;
  const double dt_ms = t_ns_ ? static_cast<double>(t_ns - *t_ns_) * 1e-6 : 0.0;
  t_ns_ = t_ns;
  T_base_tcp_last_ = T_base_tcp;

  if (leak_from_ns_ && t_ns >= *leak_from_ns_ && !leak_announced_) {
    leak_announced_ = true;
    emit(WorldEventKind::leak_started, held_.value_or(sealed_on_.value_or(-1)));
  }
  if (slip_at_ns_ && t_ns >= *slip_at_ns_ && held_) {
    slip_at_ns_.reset();
    emit(WorldEventKind::slipped, *held_);
    release("slipped off the cup");
  }
  update_seal(T_base_tcp, vacuum_on, blow_off);
  integrate_vacuum(dt_ms, vacuum_on, blow_off);
  if (held_ && (blow_off || vacuum_mbar_ < options_.hold_mbar)) {
    release(blow_off ? "blow-off" : vacuum_on ? "vacuum below hold (leak)" : "vacuum off");
  }
  nudge_neighbours(T_base_tcp);
  return true;
}

const Scene& CellWorld::pile() const {
  if (exposure_stale_) {
    update_exposed_fractions(pile_, options_.exposure_cell_mm);
    exposure_stale_ = false;
  }
  return pile_;
}

namespace {
// Where a sealed pellet sits in cup coordinates once the vacuum pulls it on: the face against the
// cup lip. A cup that lifts off within the seal tolerance (up to 1 mm) still carries the part at
// contact, not where it was left behind; a lateral offset stays as it was.
Eigen::Isometry3d pellet_on_cup(const Eigen::Isometry3d& T_base_tcp, const Cylinder& pellet, const SealCheck& check) {
  Eigen::Isometry3d T_tcp_pellet = T_base_tcp.inverse() * pellet_frame(pellet);
  T_tcp_pellet.pretranslate(Eigen::Vector3d(0, 0, -check.distance_mm));
  return T_tcp_pellet;
}
}  // namespace

std::optional<CellWorld::Seal> CellWorld::find_seal(const Eigen::Isometry3d& T_base_tcp) const {
  std::optional<Seal> best;
  for (const PelletTruth& p : pile_.pellets) {
    const SealCheck check = check_seal(p.pose, T_base_tcp, seal_tol_);
    if (!check.sealed) continue;
    if (!best || std::abs(check.distance_mm) < std::abs(best->check.distance_mm)) best = Seal{p.id, check};
  }
  return best;
}

void CellWorld::update_seal(const Eigen::Isometry3d& T_base_tcp, bool vacuum_on, bool blow_off) {
  if (held_) return;  // the pellet moves with the cup: the seal holds until released
  const std::optional<Seal> seal = find_seal(T_base_tcp);
  if (sealed_on_) {
    const int id = *sealed_on_;
    if (seal && seal->id == id) {
      T_tcp_pellet_ = pellet_on_cup(T_base_tcp, find_in_pile(id)->pose, seal->check);
      return;
    }
    sealed_on_.reset();
    if (vacuum_on && !blow_off && vacuum_mbar_ >= options_.hold_mbar) {
      held_ = id;  // T_tcp_pellet_ is from the last step the cup sat on the face
      remove_pellet(pile_, id);
      exposure_stale_ = true;
      emit(WorldEventKind::picked, id);
      return;
    }
    emit(WorldEventKind::unsealed, id);
  }
  if (seal) {
    sealed_on_ = seal->id;
    T_tcp_pellet_ = pellet_on_cup(T_base_tcp, find_in_pile(seal->id)->pose, seal->check);
    emit(WorldEventKind::sealed, seal->id, -1, Eigen::Vector3d::Zero(),
         seal->check.face == PelletFace::cap ? "cap" : "mantle");
  }
}

void CellWorld::integrate_vacuum(double dt_ms, bool vacuum_on, bool blow_off) {
  const bool sealed = sealed_on_.has_value() || held_.has_value();
  const bool leaking = leak_from_ns_ && t_ns_ && *t_ns_ >= *leak_from_ns_;
  double target = 0, tau = options_.vacuum_fall_tau_ms;
  if (blow_off) {
    tau = options_.blow_fall_tau_ms;
  } else if (vacuum_on) {
    target = !sealed ? options_.vacuum_open_cup_mbar
             : leaking ? std::min(options_.vacuum_max_mbar, leak_residual_mbar_)
                       : options_.vacuum_max_mbar;
    if (target > vacuum_mbar_) tau = options_.vacuum_rise_tau_ms;
  }
  vacuum_mbar_ = target + (vacuum_mbar_ - target) * std::exp(-dt_ms / tau);
}

std::optional<Cylinder> CellWorld::held_pose() const {
  if (!held_ || !t_ns_) return std::nullopt;
  Cylinder c;
  c.radius_mm = 0.5 * pile_.pellet.diameter_mm;
  c.length_mm = pile_.pellet.length_mm;
  const Eigen::Isometry3d T_base_pellet = T_base_tcp_last_ * T_tcp_pellet_;
  c.center_mm = T_base_pellet.translation();
  c.axis = canonical_axis(T_base_pellet.linear().col(2).normalized());
  return c;
}

void CellWorld::release(const std::string& why) {
  const std::optional<Cylinder> pose = held_pose();
  const int id = *held_;
  held_.reset();
  emit(WorldEventKind::released, id, -1, Eigen::Vector3d::Zero(), why);
  place_released(id, *pose);
}

void CellWorld::place_released(int id, const Cylinder& pose) {
  const TubeRackSpec& rack = config_.tubes;
  int caught_by = -1;
  TubeFit caught;
  for (int k = 0; k < tube_count(); ++k) {
    const Eigen::Vector3d& mouth = rack.mouths_base_mm[static_cast<std::size_t>(k)];
    const TubeFit fit = check_tube_fit(pose, mouth, rack.inner_diameter_mm);
    const bool in_height = fit.lowest_z_mm >= mouth.z() - 0.5 * pose.length_mm &&
                           fit.lowest_z_mm <= mouth.z() + options_.tube_drop_height_mm;
    if (fit.over_mouth && in_height && (caught_by < 0 || fit.offset_mm < caught.offset_mm)) {
      caught_by = k;
      caught = fit;
    }
  }
  if (caught_by >= 0 && !tubes_[static_cast<std::size_t>(caught_by)].jammed_pellet) {
    TubeState& tube = tubes_[static_cast<std::size_t>(caught_by)];
    if (static_cast<int>(tube.contents.size()) >= rack.capacity) {
      tube.jammed_pellet = id;
      emit(WorldEventKind::jammed, id, caught_by, Eigen::Vector3d::Zero(), "tube full");
    } else if (jam_tube_ && *jam_tube_ == caught_by) {
      jam_tube_.reset();
      tube.jammed_pellet = id;
      emit(WorldEventKind::jammed, id, caught_by, Eigen::Vector3d::Zero(), "injected jam");
    } else if (caught.fits) {
      tube.contents.push_back(id);
      const std::int64_t now = t_ns_.value_or(0);
      tube.beam_from_ns = now + static_cast<std::int64_t>(options_.mouth_beam_delay_ms * 1e6);
      tube.beam_until_ns = tube.beam_from_ns + static_cast<std::int64_t>(options_.mouth_beam_pulse_ms * 1e6);
      emit(WorldEventKind::inserted, id, caught_by);
    } else {
      const double max_tilt = max_insert_tilt_deg(2 * pose.radius_mm, pose.length_mm, rack.inner_diameter_mm);
      tube.jammed_pellet = id;
      emit(WorldEventKind::jammed, id, caught_by, Eigen::Vector3d::Zero(),
           "tilt " + fixed(caught.tilt_deg) + " deg (max " + fixed(max_tilt) + "), offset " +
               fixed(caught.offset_mm) + " mm, margin " + fixed(caught.margin_mm) + " mm");
    }
    return;
  }
  // Not caught (or bounced off a blocked mouth): it falls where it is.
  const BinSpec& bin = pile_.bin;
  const Eigen::Vector3d& c = pose.center_mm;
  const bool over_bin = c.x() >= bin.x_min_mm && c.x() <= bin.x_max_mm && c.y() >= bin.y_min_mm &&
                        c.y() <= bin.y_max_mm && c.z() >= bin.floor_z_mm;
  if (!over_bin) {
    lost_.push_back(id);
    emit(WorldEventKind::lost, id);
    return;
  }
  Eigen::Vector3d axis(pose.axis.x(), pose.axis.y(), 0);
  if (axis.norm() < 0.2) {
    const double angle = uniform(0, 2 * kPi);
    axis = {std::cos(angle), std::sin(angle), 0};
  }
  const double x = c.x() + uniform(-options_.fall_scatter_mm, options_.fall_scatter_mm);
  const double y = c.y() + uniform(-options_.fall_scatter_mm, options_.fall_scatter_mm);
  const Cylinder rest = drop_onto_pile(pellet_cylinders(pile_), bin, pile_.pellet, x, y, axis);
  pile_.pellets.push_back(make_pellet_truth(id, rest.center_mm, rest.axis, pile_.pellet, pile_.classification));
  exposure_stale_ = true;
  emit(WorldEventKind::fell_back, id, -1, rest.center_mm);
}

void CellWorld::nudge_neighbours(const Eigen::Isometry3d& T_base_tcp) {
  std::vector<Cylinder> hitters = {tool_volume(T_base_tcp, options_.tool_radius_mm, options_.tool_length_mm)};
  if (const std::optional<Cylinder> carried = held_pose()) hitters.push_back(*carried);
  for (PelletTruth& p : pile_.pellets) {
    if (sealed_on_ && p.id == *sealed_on_) continue;
    for (const Cylinder& hitter : hitters) {
      const double depth = penetration_mm(hitter, p.pose);
      if (depth > options_.nudge_contact_mm) push_away(p, hitter, depth);
    }
  }
}

// Pushes `p` horizontally away from the nearest point of the hitter's axis, clear of it by
// nudge_extra_mm (at most nudge_max_step_mm per step), and keeps it inside the walls.
void CellWorld::push_away(PelletTruth& p, const Cylinder& hitter, double depth_mm) {
  const double a = std::clamp((p.pose.center_mm - hitter.center_mm).dot(hitter.axis), -0.5 * hitter.length_mm,
                              0.5 * hitter.length_mm);
  Eigen::Vector3d away = p.pose.center_mm - (hitter.center_mm + a * hitter.axis);
  away.z() = 0;
  if (away.norm() < 1e-6) {
    const double angle = uniform(0, 2 * kPi);
    away = {std::cos(angle), std::sin(angle), 0};
  }
  const double distance = std::min(depth_mm + options_.nudge_extra_mm, options_.nudge_max_step_mm);
  Eigen::Vector3d moved = p.pose.center_mm + distance * away.normalized();
  const Eigen::Vector3d axis_abs = p.pose.axis.cwiseAbs();
  const Eigen::Vector3d half = 0.5 * p.pose.length_mm * axis_abs +
                               p.pose.radius_mm * (Eigen::Vector3d::Ones() - axis_abs.cwiseAbs2()).cwiseSqrt();
  const BinSpec& bin = pile_.bin;
  moved.x() = std::clamp(moved.x(), bin.x_min_mm + half.x(), std::max(bin.x_min_mm + half.x(), bin.x_max_mm - half.x()));
  moved.y() = std::clamp(moved.y(), bin.y_min_mm + half.y(), std::max(bin.y_min_mm + half.y(), bin.y_max_mm - half.y()));
  const Eigen::Vector3d displacement = moved - p.pose.center_mm;
  p.pose.center_mm = moved;
  exposure_stale_ = true;
  emit(WorldEventKind::nudged, p.id, -1, displacement, "overlap " + fixed(depth_mm) + " mm");
}

const TubeState& CellWorld::tube(int index) const {
  if (index < 0 || index >= tube_count())
    throw LimitError("cell world: no tube " + std::to_string(index) + " (rack has " +
                     std::to_string(tube_count()) + ")");
  return tubes_[static_cast<std::size_t>(index)];
}

std::optional<int> CellWorld::clear_jam(int tube_index) {
  tube(tube_index);  // range check
  TubeState& t = tubes_[static_cast<std::size_t>(tube_index)];
  const std::optional<int> taken = t.jammed_pellet;
  t.jammed_pellet.reset();
  return taken;
}

bool CellWorld::mouth_beam_interrupted(int tube_index) const {
  const TubeState& t = tube(tube_index);
  if (t.jammed_pellet) return true;
  const std::int64_t now = t_ns_.value_or(0);
  return now >= t.beam_from_ns && now < t.beam_until_ns;
}

void CellWorld::inject_jam(int tube_index) {
  tube(tube_index);  // range check
  jam_tube_ = tube_index;
}

std::vector<WorldEvent> CellWorld::drain_events() {
  std::vector<WorldEvent> out;
  out.swap(events_);
  return out;
}

void CellWorld::inject_leak(std::int64_t from_t_ns, double residual_mbar) {
  leak_from_ns_ = from_t_ns;
  leak_residual_mbar_ = std::max(0.0, residual_mbar);
  leak_announced_ = false;
}

void CellWorld::inject_slip(std::int64_t at_t_ns) { slip_at_ns_ = at_t_ns; }

void CellWorld::clear_faults() {
  leak_from_ns_.reset();
  leak_announced_ = false;
  slip_at_ns_.reset();
  jam_tube_.reset();
}

// Our own mapping from raw bits: std::uniform_real_distribution differs between libraries.
double CellWorld::uniform(double lo, double hi) {
  ++rng_draws_;
  const double unit = static_cast<double>(rng_() >> 11) * 0x1.0p-53;
  return lo + (hi - lo) * unit;
}

void CellWorld::emit(WorldEventKind kind, int pellet, int tube, const Eigen::Vector3d& d, std::string detail) {
  ++events_emitted_;
  events_.push_back(WorldEvent{t_ns_.value_or(0), kind, pellet, tube, d, std::move(detail)});
}

PelletTruth* CellWorld::find_in_pile(int id) {
  for (PelletTruth& p : pile_.pellets)
    if (p.id == id) return &p;
  return nullptr;
}

}  // namespace pelletcell::sim
