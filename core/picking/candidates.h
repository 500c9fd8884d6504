#pragma once
// Each detection as a pick candidate among its neighbours: its faces with the pellets near each
// tool path, what lies on it, how much of it the scan shows, and the judgement of a pick (and of
// one pick following another in a batch) given which pellets are already gone. The batch loops
// (pick_planner.cpp) only ask this. Internal to core/picking.
#include <Eigen/Core>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/cloud/point_cloud.h"
#include "core/geometry/cylinder.h"
#include "core/picking/faces.h"
#include "core/picking/pick_planner.h"

namespace pelletcell::picking {

// What is fixed about one face of one candidate; the neighbours are judged later, against the
// set of pellets already gone.
struct FaceEval {
  Face face;
  double wall_clearance = 1e9;
  std::vector<std::pair<int, double>> near;  // (pellet, tool gap) within kNearMm, by pellet index
  // Pellets the part would press into when lifted out along this face's approach (measured when
  // first needed: most faces are refused before).
  mutable std::optional<std::vector<int>> lift_hits;
};

struct Candidate {
  std::vector<FaceEval> faces;  // most upright approach first
  std::vector<int> lying_on;    // pellets touching it from above
  std::string fit_problem;
  double exposed = 0;                  // with every detection in place
  int expected_cells = 0, observed_cells = 0;
  std::vector<int> occluded_by;        // cells covered by each other detection (cloud planning only)
};

struct Outcome {
  PickCandidate pick;
  double clearance = 0;
};

class Planner {
 public:
  Planner(const std::vector<Detection>& detections, const PickParams& params);

  void set_exposure(int i, double fraction) { candidates_[i].exposed = fraction; }
  void measure_exposure(const PointCloud& cloud);

  // The candidate judged with the pellets in `gone` already picked.
  Outcome judge(int i, const std::vector<char>& gone) const;

  // May `k` follow the earlier member `m` in one batch? Not if they touch (picking m could move
  // k) unless m lay on k and is lifted off it, nor if m's tool path passes near k. "": it may.
  std::string follow_problem(int k, int m, const PickCandidate& pick_m, bool sequential) const;
  bool may_follow(int k, int m, const PickCandidate& pick_m, bool sequential) const {
    return follow_problem(k, m, pick_m, sequential).empty();
  }

  int size() const { return n_; }

 private:
  void describe(int i);
  const std::vector<int>& lift_hits(int i, const FaceEval& f) const;
  bool within_reach(const Face& f, int j) const;
  int covering(int i, const Eigen::Vector3f& p) const;
  double exposed_after(int i, const std::vector<char>& gone) const;

  const std::vector<Detection>& detections_;
  const PickParams& params_;
  const int n_;
  double tool_r_ = 0;
  double pile_top_ = 0;
  std::vector<Cylinder> extents_;
  std::vector<char> rests_alone_;  // lies or stands on the floor by itself (kRestToleranceMm)
  std::vector<std::vector<Eigen::Vector3d>> samples_;
  std::vector<std::vector<char>> touching_;
  std::vector<Candidate> candidates_;
};

}  // namespace pelletcell::picking
