// pelletctl calibrate-camera-laser --input SESSION.json -o mount.yaml [--config cell.yaml]
//                                  [--report REPORT.json] [--max-rms MM] [--holdout N] [--json]
// pelletctl calibrate-camera-laser --simulate SESSION.json [--config cell.yaml] [--seed N]
//                                  [--views N] [--noise MM] [--plane-error-deg DEG]
//                                  [--plane-error-mm MM] [--offset-mm MM] [--offset-deg DEG]
//                                  [--robot-error-mm MM] [--robot-error-deg DEG]
// Scanner mount through the camera (Zhang & Pless, docs/calibration.md): the first form carries
// each view's board plane, as the fixed camera saw it, into that view's flange frame and fits
// T_flange_sensor to the laser points on the board; it writes a scanner.T_flange_sensor block and
// reports the difference from the configured mount (--config, else the file's nominal): a
// cross-check of the sphere calibration at the ~0.3-1 mm level the camera's plane error allows.
// --holdout N leaves every N-th view out of the fit and reports how far its laser points land
// from its board plane under the fitted and under the configured mount.
// The second form writes a simulated session: the camera of --config, a true mount offset from
// the config's by offset-mm / offset-deg.
#include <nlohmann/json.hpp>

#include <cmath>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "core/calibration/camera_laser.h"
#include "core/calibration/camera_laser_session_json.h"
#include "core/common/error.h"
#include "core/config/config_loader.h"
#include "sim_hal/calibration/camera_laser_session_sim.h"
#include "sim_hal/calibration/sphere_session_sim.h"  // offset_mount
#include "tools/pelletctl/args.h"
#include "tools/pelletctl/calibrate_common.h"
#include "tools/pelletctl/command.h"

namespace pelletcell::cli {
namespace {

using json = nlohmann::json;

// Point-to-plane RMS of views under a mount: sum of squares and count.
std::pair<double, std::size_t> plane_residuals(const LaserPlaneView& v, const Eigen::Isometry3d& T_flange_sensor) {
  double sum = 0;
  for (const auto& p : v.p_sensor_mm) {
    const double e = v.n_A.dot(T_flange_sensor * p) - v.d_A_mm;
    sum += e * e;
  }
  return {sum, v.p_sensor_mm.size()};
}

json frame_json(const KukaFrame& f) {
  return json{{"x", f.x_mm}, {"y", f.y_mm}, {"z", f.z_mm}, {"a", f.a_deg}, {"b", f.b_deg}, {"c", f.c_deg}};
}

int simulate(const Args& args) {
  const std::string path = *args.get("--simulate");
  const CellConfig config = load_cell_config(args.get("--config").value_or(default_config_path()));
  const auto seed = static_cast<std::uint64_t>(args.get_int("--seed", 1));
  CameraLaserSessionPlan plan;
  plan.views = static_cast<int>(args.get_int("--views", plan.views));
  if (plan.views < 1 || plan.views > 1000) throw UsageError("--views must be 1..1000");
  plan.board.noise_mm = args.get_double("--noise", config.scanner.noise_sigma_mm);
  plan.board.plane_error_deg = args.get_double("--plane-error-deg", 0);
  plan.board.plane_error_mm = args.get_double("--plane-error-mm", 0);
  plan.flange_error_mm = args.get_double("--robot-error-mm", 0);
  plan.flange_error_deg = args.get_double("--robot-error-deg", 0);
  const double offset_mm = args.get_double("--offset-mm", 1.5), offset_deg = args.get_double("--offset-deg", 0.8);
  for (const double v : {plan.board.noise_mm, plan.board.plane_error_deg, plan.board.plane_error_mm,
                         plan.flange_error_mm, plan.flange_error_deg, offset_mm, offset_deg})
    if (!(v >= 0))
      throw UsageError("--noise, --plane-error-*, --robot-error-*, --offset-* must be >= 0");
  const KukaFrame nominal = config.scanner.T_flange_sensor;
  const KukaFrame truth = offset_mount(nominal, offset_mm, offset_deg, seed);
  auto sim = simulate_camera_laser_session(config.camera.T_base_camera, truth, plan, seed);
  sim.session.nominal_T_flange_sensor = nominal;
  write_text(path, format_camera_laser_session(sim.session));
  std::cout << "wrote " << path << ": " << sim.session.views.size() << " views, range noise "
            << plan.board.noise_mm << " mm, plane error " << plan.board.plane_error_deg << " deg / "
            << plan.board.plane_error_mm << " mm, robot error " << plan.flange_error_mm << " mm / "
            << plan.flange_error_deg << " deg, true mount " << frame_yaml(truth) << " (nominal "
            << frame_yaml(nominal) << ")\n";
  return kExitOk;
}

int calibrate(const Args& args) {
  const std::string input = args.require("--input");
  const std::string output = args.require("-o");
  const auto report_path = args.get("--report");
  CameraLaserOptions o;
  o.max_rms_mm = args.get_positive("--max-rms", o.max_rms_mm, "number of mm");
  const CameraLaserSession s = parse_camera_laser_session(read_text(input), input);
  std::optional<KukaFrame> configured;
  std::string configured_from;
  if (const auto cfg = args.get("--config")) {
    configured = load_cell_config(*cfg).scanner.T_flange_sensor;
    configured_from = *cfg;
  } else if (s.nominal_T_flange_sensor) {
    configured = s.nominal_T_flange_sensor;
    configured_from = input + " nominal_T_flange_sensor";
  }

  const long holdout = args.get_int("--holdout", 0);
  if (holdout < 0 || holdout == 1) throw UsageError("--holdout must be 0 (none) or >= 2");
  auto held_out = [&](std::size_t i) { return holdout > 0 && static_cast<long>(i) % holdout == holdout - 1; };
  const std::vector<LaserPlaneView> views = flange_frame_views(s);
  std::vector<LaserPlaneView> fit_views;
  for (std::size_t i = 0; i < views.size(); ++i)
    if (!held_out(i)) fit_views.push_back(views[i]);
  json rejected = json::array();
  for (std::size_t i = 0; i < views.size(); ++i)
    if (static_cast<int>(views[i].p_sensor_mm.size()) < o.min_points) {
      std::cerr << "pelletctl calibrate-camera-laser: views[" << i << "]: " << views[i].p_sensor_mm.size()
                << " laser points on the board (< " << o.min_points << "); view left out\n";
      rejected.push_back({{"index", i}, {"points", views[i].p_sensor_mm.size()}, {"reason", "too few laser points"}});
    }
  const CameraLaserResult r = calibrate_camera_laser(fit_views, o);

  json per_view = json::array();
  double held_sum = 0, held_sum_configured = 0, held_max = 0;
  std::size_t held_points = 0;
  int held_views = 0;
  for (std::size_t i = 0; i < views.size(); ++i) {
    const auto& v = views[i];
    if (static_cast<int>(v.p_sensor_mm.size()) < o.min_points) continue;
    const auto [sum, count] = plane_residuals(v, r.T_A_sensor);
    const double rms = std::sqrt(sum / static_cast<double>(count));
    per_view.push_back({{"index", i}, {"points", count}, {"rms_mm", rms}, {"held_out", held_out(i)}});
    if (!held_out(i)) continue;
    held_sum += sum;
    held_points += count;
    held_max = std::max(held_max, rms);
    ++held_views;
    if (configured) held_sum_configured += plane_residuals(v, to_isometry(*configured)).first;
  }
  json report{{"T_flange_sensor", frame_json(r.pose)},
              {"sigma", {{"x_mm", r.sigma[0]}, {"y_mm", r.sigma[1]}, {"z_mm", r.sigma[2]},
                         {"rx_deg", r.sigma[3]}, {"ry_deg", r.sigma[4]}, {"rz_deg", r.sigma[5]}}},
              {"rms_mm", r.rms_mm}, {"views_used", r.views}, {"views_in_session", s.views.size()},
              {"points", r.points}, {"min_scaled_eigenvalue", r.min_scaled_eigenvalue},
              {"views", std::move(per_view)}, {"views_rejected", std::move(rejected)}};
  std::optional<std::pair<double, double>> diff;
  if (configured) {
    const Eigen::Isometry3d T = to_isometry(*configured);
    diff = {translation_distance_mm(r.T_A_sensor, T), rotation_distance_deg(r.T_A_sensor, T)};
    report["configured"] = {{"source", configured_from}, {"T_flange_sensor", frame_json(*configured)},
                            {"difference_mm", diff->first}, {"difference_deg", diff->second}};
  }
  if (s.true_T_flange_sensor) {
    const Eigen::Isometry3d T = to_isometry(*s.true_T_flange_sensor);
    report["truth_error"] = {{"mm", translation_distance_mm(r.T_A_sensor, T)},
                             {"deg", rotation_distance_deg(r.T_A_sensor, T)}};
  }
  if (held_views > 0) {
    report["holdout"] = {{"views", held_views}, {"points", held_points},
                         {"rms_mm", std::sqrt(held_sum / static_cast<double>(held_points))}, {"max_view_rms_mm", held_max}};
    if (configured)
      report["holdout"]["configured_rms_mm"] = std::sqrt(held_sum_configured / static_cast<double>(held_points));
  }
  report["output"] = output;

  std::ostringstream yaml;
  yaml << std::fixed << std::setprecision(4)
       << "# Scanner mount from `pelletctl calibrate-camera-laser` (Zhang & Pless through the camera,\n"
       << "# docs/calibration.md): a cross-check of the sphere mount, good to the camera's plane error\n"
       << "# session: " << input << "\n"
       << "# " << r.views << " of " << s.views.size() << " views, " << r.points << " points, point-to-plane RMS "
       << r.rms_mm << " mm\n"
       << "# sigma (point noise only, a lower bound): x " << r.sigma[0] << " y " << r.sigma[1] << " z "
       << r.sigma[2] << " mm, about sensor x " << r.sigma[3] << " y " << r.sigma[4] << " z " << r.sigma[5] << " deg\n";
  if (diff)
    yaml << "# differs from " << configured_from << " by " << diff->first << " mm / " << diff->second << " deg\n";
  if (report.contains("holdout")) {
    yaml << "# held-out: " << held_views << " views, point-to-plane RMS " << report["holdout"]["rms_mm"].get<double>()
         << " mm (worst view " << held_max << ")";
    if (configured) yaml << ", under the configured mount " << report["holdout"]["configured_rms_mm"].get<double>() << " mm";
    yaml << "\n";
  }
  yaml << "# Paste into the cell file's scanner section only if the sphere calibration is not available.\n"
       << "scanner:\n  T_flange_sensor: " << frame_yaml(r.pose) << "\n";
  write_text(output, yaml.str());
  if (report_path) write_text(*report_path, report.dump(2) + "\n");

  if (args.has("--json")) {
    std::cout << report.dump() << "\n";
  } else {
    std::cout << std::fixed << std::setprecision(4) << r.views << " views, " << r.points
              << " points: T_flange_sensor " << frame_yaml(r.pose) << ", RMS " << r.rms_mm << " mm\n";
    if (diff)
      std::cout << "against " << configured_from << ": " << diff->first << " mm / " << diff->second << " deg\n";
    if (report.contains("holdout")) std::cout << "held-out: " << report["holdout"].dump() << "\n";
    if (s.true_T_flange_sensor)
      std::cout << "against the session's true mount (simulation): " << report["truth_error"].dump() << "\n";
    std::cout << "wrote " << output << (report_path ? " and " + *report_path : std::string()) << "\n";
  }
  return kExitOk;
}

int run(std::span<const std::string> raw) {
  const Args args(raw,
                  {"--input", "-o", "--config", "--report", "--max-rms", "--holdout", "--simulate", "--seed", "--views",
                   "--noise", "--plane-error-deg", "--plane-error-mm", "--offset-mm", "--offset-deg",
                   "--robot-error-mm", "--robot-error-deg"},
                  {"--json"});
  if (is_simulate_form(args)) {
    if (args.has("--report") || args.has("--max-rms") || args.has("--holdout") || args.has("--json"))
      throw UsageError("--report, --max-rms, --holdout, --json belong to --input");
    return simulate(args);
  }
  for (const char* f : {"--seed", "--views", "--noise", "--plane-error-deg", "--plane-error-mm", "--offset-mm",
                        "--offset-deg", "--robot-error-mm", "--robot-error-deg"})
    if (args.has(f)) throw UsageError(std::string(f) + " belongs to --simulate");
  return calibrate(args);
}

const CommandRegistration registration{
    "calibrate-camera-laser",
    "scanner.T_flange_sensor through the camera's board planes (--input S.json -o mount.yaml), or --simulate S.json",
    &run};

}  // namespace
}  // namespace pelletcell::cli
