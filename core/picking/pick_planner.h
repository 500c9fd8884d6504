#pragma once
// Pick selection on one scan's detections: where to put the suction cup on each pellet and from
// which direction, whether that pick is feasible, a score, the pick order (least occluded first)
// and the batch: the pellets that can be picked one after another without rescanning because no
// pick in the batch touches, uncovers or passes near a later one.
#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include "core/cloud/point_cloud.h"
#include "core/config/cell_config.h"
#include "core/detection/detector.h"

namespace pelletcell {

struct PickParams {
  PelletSpec pellet;
  BinSpec bin;
  double cup_diameter_mm = 8;
  double cup_max_tilt_deg = 30;          // tool axis from vertical
  double mantle_sag_tolerance_mm = 1.6;  // cup rim lift off a curved mantle it can still seal
  double face_margin_mm = 0.3;           // cup rim this far inside the face's edge
  double tool_radius_mm = 0;             // tool body around the approach; 0 = the cup radius
  double tool_length_mm = 80;            // tool path checked from the pick point outward
  double clearance_mm = 1.0;             // free gap the tool path needs to other pellets, walls
  double contact_tolerance_mm = 1.0;     // surface gap below which two pellets touch
  double batch_margin_mm = 2.0;          // an earlier pick's tool path must pass this far away
  double min_exposed = 0.5;              // less exposed pellets are not picked from this scan
  double max_incidence_deg = 80;         // of the scanner, for the exposure estimate
  // A sealed cup needs the pose, not a guess: a detection placed along its axis by no end in the
  // data, or off by more than this, or fitted worse than max_fit_rms_mm, is not picked.
  double max_axial_uncertainty_mm = 1.0;
  double max_fit_rms_mm = 0.15;
  // When a neighbour or a wall blocks the tool path over the top line of a lying or tilted pellet,
  // the cup may go on the mantle turned about the pellet axis (a cylinder seals all round), in 5
  // deg steps up to this far, the normal 2 deg inside cup_max_tilt_deg; every other check as for
  // the top line. Only for a pellet whose pose the data fixes (position along the axis observed,
  // fit within max_fit_rms_mm). 0: the top line only.
  double mantle_turn_max_deg = 0;
  // Two touching pellets in one batch: the later one may follow when it rests on the floor by
  // itself (lowest point within 1 mm of the floor, axis within 3 deg of level or upright: it
  // leans on nothing) and the earlier one's lift out along its approach never brings the two
  // closer. Off: touching pellets wait for a rescan (unless the earlier one lay on the later).
  bool follow_touching_at_rest = false;
};

PickParams pick_params_from_config(const CellConfig& config);

struct PickCandidate {
  Eigen::Vector3d pick_point_mm = Eigen::Vector3d::Zero();
  Eigen::Vector3d approach = Eigen::Vector3d::UnitZ();  // outward surface normal, the tool comes along -approach
  bool on_cap = false;
  double exposed = 0;
  double score = 0;
  bool pickable = false;
  std::string reason;  // why not pickable; empty when pickable
  // The detection's position along its axis is a guess (+- this, mm); the cup is on the stretch
  // of mantle the data shows, so it seals wherever the pellet really is. 0: the pose is known.
  double axial_slack_mm = 0;
  // Batch members that must be picked before this one: they lie on it or block its tool path
  // (pickable only after them; empty for a pellet that is free in the scan itself).
  std::vector<int> after;
  // A mantle pick turned about the pellet axis from the top line (deg, signed; 0: the top line).
  double turn_deg = 0;
  // Pickable but not in this scan's batch: why it waits for the rescan (which batch pellet it
  // touches or whose tool path passes near it). Empty otherwise.
  std::string waits;
};

struct PickPlan {
  std::vector<PickCandidate> picks;  // one per detection, same order
  std::vector<int> order;            // every detection, pickable ones first, best first
  std::vector<int> batch;            // pickable in this sequence from this one scan
};

// Share of each detection's expected top-visible surface that the cloud confirms (0..1).
std::vector<double> exposed_fractions(const PointCloud& cloud, const std::vector<Detection>& detections,
                                      const PickParams& params);

// `exposed` has one value per detection (from exposed_fractions or elsewhere). The batch holds
// only pellets that are free in the scan itself (no `after`).
PickPlan plan_picks(const std::vector<Detection>& detections, const std::vector<double>& exposed,
                    const PickParams& params);

// The detections that carrying detections[index] out along `approach` (params.tool_length_mm)
// brings closer than params.clearance_mm, or closer at all to one nearer than that already: the
// lift would press into them. The planner refuses such a pick until they are gone.
std::vector<int> lift_hits(const std::vector<Detection>& detections, int index, const Eigen::Vector3d& approach,
                           const PickParams& params);

// Optional last word on a pick about to join the batch (e.g. no reachable release over the
// tubes): a non-empty reason keeps it out, and out of `picks[..].pickable`.
using PickVeto = std::function<std::string(int detection, const PickCandidate& pick)>;

// From the scan's cloud: exposure is measured here, with what covers each pellet, so the batch
// continues past the pellets free in the scan: a pellet that an earlier batch member lies on or
// blocks joins after it, when the data shows enough of it once that member is gone and it does
// not touch any other earlier member.
PickPlan plan_picks(const PointCloud& cloud, const std::vector<Detection>& detections, const PickParams& params,
                    const PickVeto& veto = {});

}  // namespace pelletcell
