// bench_detection_eval [--source sim|synthetic] [--scenes N] [--seed S] [--methods a,b,...]
//                      [--counts 10,20,..] [--spacing MM] [--speed MM_S] [--config cell.yaml] [--verbose 1]
// Runs each detection method on the same clouds and prints one row per method. Scenes alternate
// 12x16 and 8x10 pellets and cycle through the counts.
//   sim (default): physics piles of the simulator scanned by the laser scanner model along the
//     default sweep and assembled by the real scan assembly (sim_source.h; --speed, default the
//     robot limit capped at 250 mm/s). "Exposed" = >= 50 % of the upward surface lit by a valid
//     traced ray of this very pellet (LaserScannerModel::trace), so occlusion and shadows count.
//   synthetic: core/detection/common/synthetic_pile.h (dropped straight down, top-down z-buffer
//     scan; --spacing); "exposed" from the measured height grid (pellet_exposure).
#include <algorithm>
#include <chrono>
#include <ctime>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "core/geometry/cylinder_surface.h"
#include "core/detection/common/exposure.h"
#include "core/detection/common/height_grid.h"
#include "core/detection/common/synthetic_pile.h"
#include "core/detection/detector.h"
#include "core/picking/pick_planner.h"
#include "core/config/config_loader.h"
#include "bench/detection_eval/sim_source.h"

using namespace pelletcell;

namespace {

struct Totals {
  int exposed_truth = 0, exposed_found = 0;
  int pickable = 0, pickable_false = 0, pick_valid = 0;
  int pickable_guessed = 0, pickable_after = 0;  // on the observed mantle stretch; after an earlier pick
  std::vector<int> batch_free;                   // baseline: only pellets free in the scan itself
  std::vector<double> centre_err, axis_err;  // matched pellets with >= 50 % exposed
  std::vector<double> centre_err_all;         // every matched pellet
  // Exposed pellets with no end in the data (sim source): excluded from centre_err, reported here.
  std::vector<double> centre_err_no_end;
  int exposed_no_end = 0, pickable_no_end = 0;
  std::vector<int> batch, batch40;
  double ms = 0;
  int scenes = 0;
  int failures = 0;
};

// CPU time of this thread: the reference machine is shared, wall time would measure the others.
double thread_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec / 1e6;
}

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string item; std::getline(ss, item, ',');) out.push_back(item);
  return out;
}

BinSpec sim_bin() {
  BinSpec b;  // config/sim-cell.yaml
  b.x_min_mm = 440, b.x_max_mm = 560, b.y_min_mm = -40, b.y_max_mm = 40;
  b.floor_z_mm = 100, b.wall_height_mm = 60, b.floor_removal_mm = 0.5;
  return b;
}

int match(const std::vector<Cylinder>& truth, const Cylinder& c, double max_centre, double max_axis) {
  int best = -1;
  double best_d = max_centre;
  for (int t = 0; t < static_cast<int>(truth.size()); ++t) {
    const double d = (truth[t].center_mm - c.center_mm).norm();
    if (d < best_d && axis_angle_deg(truth[t].axis, c.axis) < max_axis) best_d = d, best = t;
  }
  return best;
}

// The true pellet a pickable detection claims: within 1 mm and 5 deg; one placed along its axis
// by a guess claims less: its axis within 1 mm and 5 deg, its centre within the slack along it.
int truth_for_pick(const std::vector<Cylinder>& truth, const Detection& d, const PickCandidate& pick) {
  if (pick.axial_slack_mm <= 0) return match(truth, d.pose, 1.0, 5);
  for (int t = 0; t < static_cast<int>(truth.size()); ++t) {
    const Eigen::Vector3d offset = d.pose.center_mm - truth[t].center_mm;
    const double along = offset.dot(truth[t].axis);
    if (axis_angle_deg(truth[t].axis, d.pose.axis) < 5 && (offset - along * truth[t].axis).norm() < 1.0 &&
        std::abs(along) <= pick.axial_slack_mm + 0.5)
      return t;
  }
  return -1;
}

// The cup at the pick point sits on the true pellet's face (its rim inside the face's edges), along
// the face normal, with nothing above it. `gone`: true pellets already picked.
bool pick_is_valid(const std::vector<Cylinder>& truth, int t, const PickCandidate& pick, double cup_r,
                   const std::vector<char>& gone) {
  const Cylinder& c = truth[t];
  if (std::abs(surface_distance(c, pick.pick_point_mm)) > 0.5) return false;
  if (std::acos(std::clamp(surface_normal_near(c, pick.pick_point_mm).dot(pick.approach), -1.0, 1.0)) * 180 / 3.14159265 > 10) return false;
  const Eigen::Vector3d offset = pick.pick_point_mm - c.center_mm;
  const double along = offset.dot(c.axis);
  if (pick.on_cap ? (offset - along * c.axis).norm() > c.radius_mm - cup_r
                  : std::abs(along) > 0.5 * c.length_mm - cup_r)
    return false;
  // Nothing else is above the pick point.
  for (int k = 0; k < static_cast<int>(truth.size()); ++k) {
    if (k == t || gone[static_cast<std::size_t>(k)]) continue;
    const auto hit = top_hit(truth[k], pick.pick_point_mm.x(), pick.pick_point_mm.y());
    if (hit && hit->z > pick.pick_point_mm.z() + 0.5) return false;
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  int scenes = 24;
  int only_scene = -1;  // --only N: just scene N of the series (same seed, size and count)
  bool verbose = false;
  std::uint64_t seed = 1;
  double spacing = 0.1;
  std::vector<std::string> methods = detector_names();
  std::vector<int> counts = {10, 20, 30, 40, 50, 60};
  std::string source = "sim", config_path;
  double speed = 0;
  int sweeps = 1;
  bool use_views = true;  // tell the detectors where the scanner looked from (sim source)
  if (argc % 2 == 0) {  // flags come in pairs: a lone one (e.g. --help) is not silently ignored
    std::fprintf(stderr, "usage: bench_detection_eval [--source sim|synthetic] [--scenes N] [--seed S] "
                         "[--methods a,b,...] [--counts a,b,...] [--speed MM_S] [--spacing MM] [--config F] "
                         "[--sweeps 1|2] [--views 0|1] [--only N] [--verbose 0|1]\n%s needs a value\n", argv[argc - 1]);
    return 2;
  }
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i], value = argv[i + 1];
    if (flag == "--scenes") scenes = std::atoi(value.c_str());
    else if (flag == "--seed") seed = std::strtoull(value.c_str(), nullptr, 10);
    else if (flag == "--methods") methods = split(value);
    else if (flag == "--verbose") verbose = value == "1";
    else if (flag == "--only") only_scene = std::atoi(value.c_str());
    else if (flag == "--sweeps" && (value == "1" || value == "2")) sweeps = std::atoi(value.c_str());
    else if (flag == "--views" && (value == "0" || value == "1")) use_views = value == "1";
    else if (flag == "--spacing") spacing = std::atof(value.c_str());
    else if (flag == "--speed") speed = std::atof(value.c_str());
    else if (flag == "--config") config_path = value;
    else if (flag == "--source" && (value == "sim" || value == "synthetic")) source = value;
    else if (flag == "--counts") {
      counts.clear();
      for (const auto& c : split(value)) counts.push_back(std::atoi(c.c_str()));
    } else {
      std::fprintf(stderr, "unknown flag %s\n", flag.c_str());
      return 2;
    }
  }
  std::map<std::string, Totals> totals;
  double total_points = 0;
  const CellConfig config = source == "sim" ? load_cell_config(config_path.empty() ? default_config_path() : config_path)
                                            : CellConfig{};
  if (speed <= 0) speed = std::min(250.0, config.robot.max_speed_mm_s);
  double observed_cell_mm = 0;
  for (int s = 0; s < scenes; ++s) {
    if (only_scene >= 0 && s != only_scene) continue;
    SyntheticPileParams sp;
    sp.bin = source == "sim" ? config.bin : sim_bin();
    const bool small = s % 2 == 1;
    sp.pellet.diameter_mm = small ? 8 : 12;
    sp.pellet.length_mm = small ? 10 : 16;
    sp.pellets = counts[static_cast<std::size_t>(s / 2) % counts.size()];
    sp.seed = seed + static_cast<std::uint64_t>(s);
    sp.spacing_mm = spacing;
    SyntheticPile pile;
    std::vector<double> exposure_of;  // per truth pellet, the fraction "exposed" is judged on
    std::vector<char> end_seen;       // per truth pellet: its position along the axis is in the data
    std::vector<ScanView> views;
    if (source == "sim") {
      eval::SimScene scene = eval::make_sim_scene(config, sp.pellet, sp.pellets, sp.seed, speed, sweeps);
      if (use_views) views = scene.views;
      pile.pellets = std::move(scene.pellets);
      pile.cloud = std::move(scene.cloud);
      exposure_of = std::move(scene.observed_fraction);
      end_seen = std::move(scene.end_observed);
      observed_cell_mm = scene.observed_cell_mm;
    } else {
      pile = make_synthetic_pile(sp);
      HeightGridParams gp;
      gp.cell_mm = std::clamp(sp.pellet.diameter_mm / 24.0, 0.25, 0.5);
      const HeightGrid grid(pile.cloud, sp.bin, gp);
      for (const auto& c : pile.pellets) exposure_of.push_back(pellet_exposure(grid, c).fraction());
      end_seen.assign(pile.pellets.size(), 1);  // not judged on synthetic piles
    }
    total_points += static_cast<double>(pile.cloud.size());
    std::vector<char> exposed(pile.pellets.size());
    for (std::size_t t = 0; t < pile.pellets.size(); ++t) exposed[t] = exposure_of[t] >= 0.5;

    DetectionParams dp;
    dp.pellet = sp.pellet;
    dp.bin = sp.bin;
    dp.views = views;
    PickParams pp;
    pp.pellet = sp.pellet;
    pp.bin = sp.bin;
    pp.cup_diameter_mm = small ? 5 : 8;
    const double R = 0.5 * sp.pellet.diameter_mm;
    for (const auto& method : methods) {
      Totals& tot = totals[method];
      ++tot.scenes;
      std::vector<Detection> dets;
      try {
        auto detector = make_detector(method);
        const double c0 = thread_cpu_ms();
        dets = detector->detect(pile.cloud, dp);
        tot.ms += thread_cpu_ms() - c0;
      } catch (const std::exception& e) {
        std::fprintf(stderr, "%s scene %d: %s\n", method.c_str(), s, e.what());
        ++tot.failures;
        continue;
      }
      std::vector<char> found(pile.pellets.size(), 0);
      std::vector<int> matched(dets.size(), -1);
      for (std::size_t d = 0; d < dets.size(); ++d) {
        const int t = match(pile.pellets, dets[d].pose, 0.5 * R, 15);
        matched[d] = t;
        if (t < 0) continue;
        found[static_cast<std::size_t>(t)] = 1;
        const double centre_error = (dets[d].pose.center_mm - pile.pellets[t].center_mm).norm();
        tot.centre_err_all.push_back(centre_error);
        if (!exposed[static_cast<std::size_t>(t)]) continue;
        tot.axis_err.push_back(axis_angle_deg(dets[d].pose.axis, pile.pellets[t].axis));
        if (!end_seen[static_cast<std::size_t>(t)]) {
          tot.centre_err_no_end.push_back(centre_error);
          continue;
        }
        tot.centre_err.push_back(centre_error);
        if (verbose && tot.centre_err.back() > 0.15) {
          const auto& tc = pile.pellets[static_cast<std::size_t>(t)];
          std::fprintf(stderr, "%s scene %d truth %d at %.1f %.1f tilt %.1f exposed %.2f: centre error %.3f (d %.3f %.3f %.3f) axis %.2f\n",
                       method.c_str(), s, t, tc.center_mm.x(), tc.center_mm.y(), tilt_deg(tc.axis), exposure_of[static_cast<std::size_t>(t)],
                       tot.centre_err.back(), dets[d].pose.center_mm.x() - tc.center_mm.x(),
                       dets[d].pose.center_mm.y() - tc.center_mm.y(), dets[d].pose.center_mm.z() - tc.center_mm.z(),
                       tot.axis_err.back());
          for (double e : {-1.0, 1.0}) {  // what touches each end: the usual cause of axial error
            const Eigen::Vector3d end = tc.center_mm + e * 0.5 * tc.length_mm * tc.axis;
            double gap = 1e9;
            int who = -1;
            for (std::size_t k = 0; k < pile.pellets.size(); ++k) {
              if (static_cast<int>(k) == t) continue;
              const double g = surface_distance(pile.pellets[k], end);
              if (g < gap) gap = g, who = static_cast<int>(k);
            }
            std::fprintf(stderr, "    end %+.0f: nearest pellet %d gap %.2f (its tilt %.1f, axis angle %.1f), wall gap %.2f\n", e, who, gap,
                         tilt_deg(pile.pellets[static_cast<std::size_t>(who)].axis),
                         axis_angle_deg(pile.pellets[static_cast<std::size_t>(who)].axis, tc.axis),
                         std::min({end.x() - sp.bin.x_min_mm, sp.bin.x_max_mm - end.x(), end.y() - sp.bin.y_min_mm, sp.bin.y_max_mm - end.y()}));
          }
        }
      }
      for (std::size_t t = 0; t < pile.pellets.size(); ++t) {
        if (!exposed[t]) continue;
        ++tot.exposed_truth;
        tot.exposed_no_end += end_seen[t] ? 0 : 1;
        tot.exposed_found += found[t];
        if (verbose && !found[t]) {
          const Cylinder& tc = pile.pellets[t];
          double nearest = 1e9, angle = 0;
          for (const auto& d : dets) {
            const double dist = (d.pose.center_mm - tc.center_mm).norm();
            if (dist < nearest) nearest = dist, angle = axis_angle_deg(d.pose.axis, tc.axis);
          }
          std::fprintf(stderr, "%s scene %d truth %zu at %.1f %.1f %.1f axis %.2f %.2f %.2f tilt %.1f exposed %.2f: missed (nearest detection %.2f mm, %.1f deg)\n",
                       method.c_str(), s, t, tc.center_mm.x(), tc.center_mm.y(), tc.center_mm.z(), tc.axis.x(), tc.axis.y(),
                       tc.axis.z(), tilt_deg(tc.axis), exposure_of[t], nearest, angle);
        }
      }
      const auto free_plan = plan_picks(dets, exposed_fractions(pile.cloud, dets, pp), pp);
      tot.batch_free.push_back(static_cast<int>(free_plan.batch.size()));
      const auto plan = plan_picks(pile.cloud, dets, pp);
      // Batch members are judged against the truth with the earlier members' pellets gone.
      std::vector<char> gone(pile.pellets.size(), 0);
      std::vector<std::vector<char>> gone_before(dets.size(), gone);
      for (int d : plan.batch) {
        gone_before[static_cast<std::size_t>(d)] = gone;
        const int t = truth_for_pick(pile.pellets, dets[static_cast<std::size_t>(d)], plan.picks[static_cast<std::size_t>(d)]);
        if (t >= 0) gone[static_cast<std::size_t>(t)] = 1;
      }
      for (std::size_t d = 0; d < dets.size(); ++d) {
        if (!plan.picks[d].pickable) continue;
        ++tot.pickable;
        tot.pickable_guessed += plan.picks[d].axial_slack_mm > 0 ? 1 : 0;
        tot.pickable_after += plan.picks[d].after.empty() ? 0 : 1;
        if (matched[d] >= 0 && !end_seen[static_cast<std::size_t>(matched[d])]) ++tot.pickable_no_end;
        const int t = truth_for_pick(pile.pellets, dets[d], plan.picks[d]);
        if (t < 0) {
          if (verbose) {
            const int near = match(pile.pellets, dets[d].pose, 3 * R, 90);
            const double dist = near < 0 ? -1 : (dets[d].pose.center_mm - pile.pellets[near].center_mm).norm();
            std::fprintf(stderr, "%s scene %d detection %zu at %.1f %.1f %.1f: false pickable (nearest truth %d at %.2f mm, %.1f deg), rms %.3f confidence %.2f, axial slack %.1f, after %zu picks, %s in the free plan\n",
                         method.c_str(), s, d, dets[d].pose.center_mm.x(), dets[d].pose.center_mm.y(), dets[d].pose.center_mm.z(),
                         near, dist, near < 0 ? 0.0 : axis_angle_deg(dets[d].pose.axis, pile.pellets[near].axis),
                         dets[d].fit_rms_mm, dets[d].confidence, plan.picks[d].axial_slack_mm, plan.picks[d].after.size(),
                         free_plan.picks[d].pickable ? "pickable" : "not pickable");
            std::fprintf(stderr, "    exposed %.2f (with the earlier picks in place %.2f), free-plan reason: %s\n", plan.picks[d].exposed, free_plan.picks[d].exposed, free_plan.picks[d].reason.c_str());
          }
          ++tot.pickable_false;
          continue;
        }
        tot.pick_valid += pick_is_valid(pile.pellets, t, plan.picks[d], 0.5 * pp.cup_diameter_mm, gone_before[d]) ? 1 : 0;
      }
      tot.batch.push_back(static_cast<int>(plan.batch.size()));
      if (sp.pellets == 40) tot.batch40.push_back(static_cast<int>(plan.batch.size()));
    }
  }
  std::string count_list;
  for (int k : counts) {
    if (!count_list.empty()) count_list.push_back(',');
    count_list.append(std::to_string(k));
  }
  if (source == "sim") {
    std::printf("source sim: physics piles, scanner model, %d sweep%s at %.0f mm/s%s, assembled clouds%s; exposed = traced observation on %.2f mm cells\n",
                sweeps, sweeps == 2 ? "s" : "", speed, sweeps == 2 ? " (second with the sensor turned 180 deg), merged" : "",
                use_views ? ", scan views given to the detectors" : "", observed_cell_mm);
  } else {
    std::printf("source synthetic: straight-down drops, z-buffer scan, spacing %.2f mm; exposed = height-grid exposure\n", spacing);
  }
  std::printf("%d scenes (seeds %llu..%llu, %s pellets, 12x16 and 8x10 alternating), %.2f M points/scene on average\n\n",
              scenes, static_cast<unsigned long long>(seed), static_cast<unsigned long long>(seed + scenes - 1),
              count_list.c_str(),
              total_points / std::max(1, scenes) / 1e6);
  std::printf("| method | recall (>=50%% exposed) | pickable | false pickable | centre RMS mm | centre max mm | centre RMS all matched | axis mean deg | axis max deg | pick valid | mean batch (free only) | batch @40 | CPU ms/scene | no end seen: n, centre RMS, pickable | pickable: guessed axis, after a pick |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const auto& method : methods) {
    const Totals& t = totals[method];
    double sq = 0, cmax = 0, asum = 0, amax = 0;
    for (double e : t.centre_err) sq += e * e, cmax = std::max(cmax, e);
    for (double e : t.axis_err) asum += e, amax = std::max(amax, e);
    const double n = std::max<std::size_t>(1, t.centre_err.size());
    double sq_all = 0;
    for (double e : t.centre_err_all) sq_all += e * e;
    const double rms_all = std::sqrt(sq_all / std::max<std::size_t>(1, t.centre_err_all.size()));
    auto mean = [](const std::vector<int>& v) { double s = 0; for (int x : v) s += x; return v.empty() ? 0.0 : s / v.size(); };
    double sq_no_end = 0;
    for (double e : t.centre_err_no_end) sq_no_end += e * e;
    const double rms_no_end = std::sqrt(sq_no_end / std::max<std::size_t>(1, t.centre_err_no_end.size()));
    std::string failed;
    if (t.failures) failed.append(" ").append(std::to_string(t.failures)).append(" failed");
    std::printf("| %s | %.1f %% (%d/%d) | %d | %d | %.3f | %.3f | %.3f | %.2f | %.2f | %.1f %% | %.1f (%.1f) | %.1f | %.1f | %d, %.2f, %d | %d, %d |%s\n",
                method.c_str(), 100.0 * t.exposed_found / std::max(1, t.exposed_truth), t.exposed_found,
                t.exposed_truth, t.pickable, t.pickable_false, std::sqrt(sq / n), cmax, rms_all, asum / n, amax,
                100.0 * t.pick_valid / std::max(1, t.pickable), mean(t.batch), mean(t.batch_free), mean(t.batch40),
                t.ms / std::max(1, t.scenes - t.failures), t.exposed_no_end, rms_no_end, t.pickable_no_end,
                t.pickable_guessed, t.pickable_after, failed.c_str());
  }
  return 0;
}
