// pelletctl calibrate-scanner --input SESSION.json -o mount.yaml [--config cell.yaml]
//                             [--radius MM] [--holdout N] [--json]
// pelletctl calibrate-scanner --simulate SESSION.json [--config cell.yaml] [--seed N]
//                             [--noise MM] [--offset-mm MM] [--offset-deg DEG]
//                             [--stations-per-ring N] [--robot-error-mm MM] [--robot-error-deg DEG]
// Scanner-to-flange calibration with the sphere method (docs/calibration.md). The first form fits
// scanner.T_flange_sensor to a session file (flange poses + profile points of a sphere), starting
// from the nominal mount of --config (else the file's nominal_T_flange_sensor), and writes the
// result as a scanner.T_flange_sensor block to paste into the cell file; --holdout N leaves every
// N-th station out of the fit and reports how well the fit predicts it. The second form writes a
// session file from the simulated sphere with a true mount offset from the nominal one.
#include <iomanip>
#include <iostream>
#include <sstream>

#include "core/calibration/sphere_hand_eye.h"
#include "core/calibration/sphere_session_json.h"
#include "core/common/error.h"
#include "core/config/config_loader.h"
#include "sim_hal/calibration/sphere_session_sim.h"
#include "tools/pelletctl/args.h"
#include "tools/pelletctl/calibrate_common.h"
#include "tools/pelletctl/command.h"

namespace pelletcell::cli {
namespace {

std::string mount_yaml(const SphereCalibrationResult& r, const std::string& input,
                       const std::optional<SpherePredictionCheck>& held) {
  std::ostringstream out;
  out << std::fixed << std::setprecision(4);
  out << "# Scanner mount from `pelletctl calibrate-scanner` (sphere method, docs/calibration.md)\n"
      << "# session: " << input << "\n"
      << "# " << r.profiles_used << " profiles, " << r.points_used << " points, residual RMS "
      << r.rms_mm << " mm, max mount correlation " << std::setprecision(3)
      << r.max_mount_correlation << std::setprecision(4) << "\n"
      << "# sigma: x " << r.mount_sigma[0] << " y " << r.mount_sigma[1] << " z "
      << r.mount_sigma[2] << " mm, a " << r.mount_sigma[3] << " b " << r.mount_sigma[4] << " c "
      << r.mount_sigma[5] << " deg\n";
  if (held)
    out << "# held-out: " << held->profiles << " profiles, RMS " << held->rms_mm
        << " mm, centre shift " << held->center_shift_mm << " mm\n";
  out << "# Paste into the cell file's scanner section.\n"
      << "scanner:\n  T_flange_sensor: " << frame_yaml(r.mount) << "\n";
  return out.str();
}

int simulate(const Args& args) {
  const std::string path = *args.get("--simulate");
  const CellConfig config = load_cell_config(args.get("--config").value_or(default_config_path()));
  const auto seed = static_cast<std::uint64_t>(args.get_int("--seed", 1));
  ScannerSpec spec = config.scanner;
  if (const auto noise = args.get_double("--noise")) {
    if (!(*noise >= 0)) throw UsageError("--noise must be >= 0 mm");
    spec.noise_sigma_mm = *noise;
  }
  const double offset_mm = args.get_double("--offset-mm", 1.5);
  const double offset_deg = args.get_double("--offset-deg", 0.8);
  SphereSessionPlan plan;
  plan.azimuths = static_cast<int>(args.get_int("--stations-per-ring", plan.azimuths));
  if (plan.azimuths < 1) throw UsageError("--stations-per-ring must be >= 1");
  plan.flange_error_mm = args.get_double("--robot-error-mm", 0);
  plan.flange_error_deg = args.get_double("--robot-error-deg", 0);
  const KukaFrame nominal = config.scanner.T_flange_sensor;
  const KukaFrame truth = offset_mount(nominal, offset_mm, offset_deg, seed);
  const SphereTarget target;
  const auto sim = simulate_sphere_session(spec, truth, target, plan, seed);
  SphereSession s;
  s.sphere_radius_mm = target.radius_mm;
  s.nominal_T_flange_sensor = nominal;
  s.true_T_flange_sensor = truth;
  s.profiles = sim.profiles;
  s.station_of_profile = sim.station_of_profile;
  write_text(path, format_sphere_session(s));
  std::cout << "wrote " << path << ": " << sim.stations << " stations, " << sim.profiles.size()
            << " profiles, noise " << spec.noise_sigma_mm << " mm, true mount "
            << frame_yaml(truth) << " (nominal " << frame_yaml(nominal) << ")\n";
  return kExitOk;
}

int calibrate(const Args& args) {
  const std::string input = args.require("--input");
  const std::string output = args.require("-o");
  SphereSession s = parse_sphere_session(read_text(input), input);
  SphereCalibrationOptions o;
  o.sphere_radius_mm = args.get_double("--radius", s.sphere_radius_mm);
  if (const auto cfg = args.get("--config")) {
    o.initial_T_flange_sensor = load_cell_config(*cfg).scanner.T_flange_sensor;
  } else if (s.nominal_T_flange_sensor) {
    o.initial_T_flange_sensor = *s.nominal_T_flange_sensor;
  } else {
    throw UsageError(input + " has no nominal_T_flange_sensor: give --config with the nominal mount");
  }
  const long holdout = args.get_int("--holdout", 0);
  if (holdout < 0 || holdout == 1) throw UsageError("--holdout must be 0 (none) or >= 2");
  std::vector<SphereProfile> fit, held;
  for (std::size_t i = 0; i < s.profiles.size(); ++i) {
    const long station = s.station_of_profile[i] >= 0 ? s.station_of_profile[i] : static_cast<long>(i);
    (holdout > 0 && station % holdout == holdout - 1 ? held : fit).push_back(s.profiles[i]);
  }
  const SphereCalibrationResult r = calibrate_scanner_sphere(fit, o);
  std::optional<SpherePredictionCheck> check;
  if (!held.empty()) check = check_sphere_prediction(r, held, o.sphere_radius_mm);
  write_text(output, mount_yaml(r, input, check));

  std::cout << std::fixed << std::setprecision(5);
  std::optional<std::pair<double, double>> truth_error;
  if (s.true_T_flange_sensor) {
    const Eigen::Isometry3d T = to_isometry(*s.true_T_flange_sensor);
    truth_error = {translation_distance_mm(r.T_flange_sensor, T), rotation_distance_deg(r.T_flange_sensor, T)};
  }
  if (args.has("--json")) {
    const KukaFrame& m = r.mount;
    std::cout << "{\"T_flange_sensor\":{\"x\":" << m.x_mm << ",\"y\":" << m.y_mm << ",\"z\":" << m.z_mm
              << ",\"a\":" << m.a_deg << ",\"b\":" << m.b_deg << ",\"c\":" << m.c_deg << "}"
              << ",\"sigma\":[" << r.mount_sigma[0];
    for (int i = 1; i < 6; ++i) std::cout << "," << r.mount_sigma[static_cast<std::size_t>(i)];
    std::cout << "],\"rms_mm\":" << r.rms_mm << ",\"profiles\":" << r.profiles_used
              << ",\"points\":" << r.points_used << ",\"max_mount_correlation\":"
              << r.max_mount_correlation;
    if (check)
      std::cout << ",\"holdout\":{\"profiles\":" << check->profiles << ",\"rms_mm\":" << check->rms_mm
                << ",\"center_shift_mm\":" << check->center_shift_mm << "}";
    if (truth_error)
      std::cout << ",\"truth_error\":{\"mm\":" << truth_error->first << ",\"deg\":" << truth_error->second << "}";
    std::cout << ",\"output\":\"" << output << "\"}\n";
  } else {
    std::cout << describe(r);
    if (check)
      std::cout << "held-out: " << check->profiles << " profiles, " << check->points
                << " points, RMS " << check->rms_mm << " mm (max " << check->max_abs_mm
                << "), centre shift " << check->center_shift_mm << " mm\n";
    if (truth_error)
      std::cout << "against the session's true mount (simulation): " << truth_error->first
                << " mm, " << truth_error->second << " deg\n";
    std::cout << "wrote " << output << "\n";
  }
  return kExitOk;
}

int run(std::span<const std::string> raw) {
  const Args args(raw,
                  {"--input", "-o", "--config", "--radius", "--holdout", "--simulate", "--seed",
                   "--noise", "--offset-mm", "--offset-deg", "--stations-per-ring",
                   "--robot-error-mm", "--robot-error-deg"},
                  {"--json"});
  if (is_simulate_form(args)) return simulate(args);
  return calibrate(args);
}

const CommandRegistration registration{
    "calibrate-scanner",
    "fit scanner.T_flange_sensor to sphere profiles (--input S.json -o mount.yaml), or --simulate S.json",
    &run};

}  // namespace
}  // namespace pelletcell::cli
