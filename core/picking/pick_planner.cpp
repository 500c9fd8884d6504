// Pick planning's entry points and its two batch loops: the free batch of one scan's judgement
// (plan_picks from exposures) and the batch grown one pick at a time (plan_picks from the cloud).
// What one pick is worth and whether one may follow another: candidates.h.
#include "core/picking/pick_planner.h"

#include <algorithm>
#include <numeric>
#include <optional>

#include "core/common/error.h"
#include "core/picking/candidates.h"

namespace pelletcell {
namespace {

using picking::Planner;

std::vector<int> pickable_first(const std::vector<PickCandidate>& picks) {
  std::vector<int> order(picks.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    if (picks[a].pickable != picks[b].pickable) return picks[a].pickable;
    return picks[a].score > picks[b].score;
  });
  return order;
}

// Every pellet judged with none gone; the batch: walk the order, take what may follow every
// earlier member.
PickPlan plan_free_batch(const Planner& planner) {
  const int n = planner.size();
  PickPlan plan;
  const std::vector<char> none(n, 0);
  for (int i = 0; i < n; ++i) plan.picks.push_back(planner.judge(i, none).pick);
  plan.order = pickable_first(plan.picks);
  for (int k : plan.order) {
    if (!plan.picks[k].pickable) break;
    const bool ok = std::all_of(plan.batch.begin(), plan.batch.end(),
                                [&](int m) { return planner.may_follow(k, m, plan.picks[m], false); });
    if (ok) plan.batch.push_back(k);
  }
  return plan;
}

// The batch grown one pick at a time: after each member is taken as gone, every other pellet is
// judged again and the best that may now be picked and may follow every member joins.
PickPlan plan_sequential_batch(const Planner& planner, const PickVeto& veto) {
  const int n = planner.size();
  PickPlan plan;
  std::vector<char> gone(n, 0), refused(n, 0);
  // The veto looks at the pick point and approach: asked again only when they changed.
  std::vector<std::optional<Eigen::Vector3d>> approved_at(n);
  for (int i = 0; i < n; ++i) plan.picks.push_back(planner.judge(i, gone).pick);
  while (true) {
    int best = -1;
    PickCandidate best_pick;
    for (int k = 0; k < n; ++k) {
      if (gone[k] || refused[k]) continue;
      PickCandidate pick = planner.judge(k, gone).pick;
      if (!pick.pickable || (best >= 0 && pick.score <= best_pick.score)) continue;
      const bool ok = std::all_of(plan.batch.begin(), plan.batch.end(),
                                  [&](int m) { return planner.may_follow(k, m, plan.picks[m], true); });
      if (!ok) continue;
      const bool approved = approved_at[k] && (*approved_at[k] - pick.pick_point_mm).norm() < 1e-9;
      if (veto && !approved) {
        if (std::string why = veto(k, pick); !why.empty()) {
          refused[k] = 1;
          plan.picks[k].pickable = false;
          plan.picks[k].reason = std::move(why);
          continue;
        }
        approved_at[k] = pick.pick_point_mm;
      }
      best = k;
      best_pick = std::move(pick);
    }
    if (best < 0) break;
    plan.picks[best] = std::move(best_pick);
    plan.batch.push_back(best);
    gone[best] = 1;
  }
  // A pellet refused with nothing gone was refused for the first check that failed then, which
  // may name a batch pellet ("tool path hits pellet 20" with 20 picked first): say what keeps it
  // once the batch is gone, the state the next scan will judge.
  for (int k = 0; k < n; ++k) {
    if (gone[k] || refused[k]) continue;
    PickCandidate& pick = plan.picks[k];
    if (!pick.pickable) {
      const PickCandidate now = planner.judge(k, gone).pick;
      if (!now.pickable) {
        pick.reason = now.reason;
        continue;
      }
    }
    for (int m : plan.batch) {
      if (std::string why = planner.follow_problem(k, m, plan.picks[m], true); !why.empty()) {
        (pick.pickable ? pick.waits : pick.reason) = (pick.pickable ? "" : "waits for a rescan: ") + why;
        break;
      }
    }
  }
  plan.order = pickable_first(plan.picks);
  return plan;
}

}  // namespace

PickParams pick_params_from_config(const CellConfig& config) {
  PickParams p;
  p.pellet = config.pellet;
  p.bin = config.bin;
  p.cup_diameter_mm = config.gripper.cup_diameter_mm;
  p.cup_max_tilt_deg = config.gripper.cup_max_tilt_deg;
  p.tool_radius_mm = config.gripper.tool_radius_mm;  // the same body the sim world collides with
  p.tool_length_mm = config.gripper.tool_length_mm;
  p.max_incidence_deg = config.scanner.max_incidence_deg;
  p.follow_touching_at_rest = true;
  p.mantle_turn_max_deg = config.picking.turned_in_plan ? 60 : 0;
  return p;
}

PickPlan plan_picks(const std::vector<Detection>& detections, const std::vector<double>& exposed,
                    const PickParams& params) {
  if (exposed.size() != detections.size()) throw Error("plan_picks: one exposure per detection expected");
  Planner planner(detections, params);
  for (int i = 0; i < planner.size(); ++i) planner.set_exposure(i, exposed[static_cast<std::size_t>(i)]);
  return plan_free_batch(planner);
}

PickPlan plan_picks(const PointCloud& cloud, const std::vector<Detection>& detections, const PickParams& params,
                    const PickVeto& veto) {
  Planner planner(detections, params);
  planner.measure_exposure(cloud);
  return plan_sequential_batch(planner, veto);
}

}  // namespace pelletcell
