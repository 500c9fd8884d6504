// pelletctl calibrate-tcp --input SESSION.json -o tcp.yaml [--config cell.yaml] [--holdout N]
//                         [--max-condition X] [--max-rms MM] [--json]
// pelletctl calibrate-tcp --simulate SESSION.json [--config cell.yaml] [--seed N] [--poses N]
//                         [--tilt-deg DEG] [--touch-error-mm MM] [--robot-error-mm MM]
//                         [--robot-error-deg DEG] [--offset-mm MM]
// Tool centre point by the pivot (KUKA XYZ 4-point, N points) method (docs/calibration.md): the
// first form fits the TCP position on the flange to the flange poses at which the tip touched one
// fixed point and writes gripper.T_flange_tcp to paste into the cell file; its orientation (a b
// c), which a pivot cannot see, is kept from --config (else the file's nominal). --holdout N
// leaves every N-th pose out and reports how far the fitted TCP lands from the point on them.
// The second form writes a simulated session: a true TCP offset from the config's by offset-mm,
// touch and robot pose errors as given.
#include <nlohmann/json.hpp>

#include <iomanip>
#include <iostream>
#include <sstream>

#include "core/calibration/tcp_pivot.h"
#include "core/calibration/tcp_session_json.h"
#include "core/common/error.h"
#include "core/config/config_loader.h"
#include "sim_hal/calibration/tcp_session_sim.h"
#include "tools/pelletctl/args.h"
#include "tools/pelletctl/calibrate_common.h"
#include "tools/pelletctl/command.h"

namespace pelletcell::cli {
namespace {

using json = nlohmann::json;

int simulate(const Args& args) {
  const std::string path = *args.get("--simulate");
  const CellConfig config = load_cell_config(args.get("--config").value_or(default_config_path()));
  const auto seed = static_cast<std::uint64_t>(args.get_int("--seed", 1));
  TcpSessionPlan plan;
  plan.poses = static_cast<int>(args.get_int("--poses", plan.poses));
  if (plan.poses < 1 || plan.poses > 1000) throw UsageError("--poses must be 1..1000");
  plan.tilt_deg = args.get_double("--tilt-deg", plan.tilt_deg);
  if (!(plan.tilt_deg >= 0 && plan.tilt_deg <= 80)) throw UsageError("--tilt-deg must be 0..80");
  plan.touch_error_mm = args.get_double("--touch-error-mm", plan.touch_error_mm);
  plan.flange_error_mm = args.get_double("--robot-error-mm", 0);
  plan.flange_error_deg = args.get_double("--robot-error-deg", 0);
  if (!(plan.touch_error_mm >= 0 && plan.flange_error_mm >= 0 && plan.flange_error_deg >= 0))
    throw UsageError("--touch-error-mm, --robot-error-mm, --robot-error-deg must be >= 0");
  const double offset_mm = args.get_double("--offset-mm", 2.0);
  const KukaFrame nominal = config.gripper.T_flange_tcp;
  const KukaFrame truth = offset_tcp(nominal, offset_mm, seed);
  const auto sim = simulate_tcp_session(truth, plan, seed);
  TcpSession s;
  s.nominal_T_flange_tcp = nominal;
  s.true_T_flange_tcp = truth;
  s.true_pivot_base_mm = sim.pivot_base_mm;
  for (const auto& T : sim.T_base_flange) s.T_base_flange.push_back(to_kuka(T));
  write_text(path, format_tcp_session(s));
  std::cout << "wrote " << path << ": " << s.T_base_flange.size() << " poses tilted " << plan.tilt_deg
            << " deg, touch error " << plan.touch_error_mm << " mm, robot error " << plan.flange_error_mm
            << " mm / " << plan.flange_error_deg << " deg, true TCP " << frame_yaml(truth) << " (nominal "
            << frame_yaml(nominal) << ")\n";
  return kExitOk;
}

int calibrate(const Args& args) {
  const std::string input = args.require("--input");
  const std::string output = args.require("-o");
  const TcpSession s = parse_tcp_session(read_text(input), input);
  TcpPivotOptions o;
  o.max_condition = args.get_positive("--max-condition", o.max_condition);
  o.max_rms_mm = args.get_positive("--max-rms", o.max_rms_mm, "number of mm");
  KukaFrame orientation;  // a b c of the tool frame: not measured, kept from the nominal
  std::string orientation_from = "none given: 0 0 0";
  if (const auto cfg = args.get("--config")) {
    orientation = load_cell_config(*cfg).gripper.T_flange_tcp;
    orientation_from = *cfg;
  } else if (s.nominal_T_flange_tcp) {
    orientation = *s.nominal_T_flange_tcp;
    orientation_from = input + " nominal_T_flange_tcp";
  }
  const long holdout = args.get_int("--holdout", 0);
  if (holdout < 0 || holdout == 1) throw UsageError("--holdout must be 0 (none) or >= 2");
  std::vector<Eigen::Isometry3d> fit, held;
  for (std::size_t i = 0; i < s.T_base_flange.size(); ++i)
    (holdout > 0 && static_cast<long>(i) % holdout == holdout - 1 ? held : fit)
        .push_back(to_isometry(s.T_base_flange[i]));
  const TcpPivotResult r = calibrate_tcp_pivot(fit, o);
  std::optional<TcpPivotPrediction> check;
  if (!held.empty()) check = check_tcp_prediction(r.p_flange_tcp_mm, r.p_base_pivot_mm, held);

  KukaFrame tcp = orientation;
  tcp.x_mm = r.p_flange_tcp_mm.x();
  tcp.y_mm = r.p_flange_tcp_mm.y();
  tcp.z_mm = r.p_flange_tcp_mm.z();
  std::ostringstream yaml;
  yaml << std::fixed << std::setprecision(4)
       << "# TCP from `pelletctl calibrate-tcp` (pivot, N points; docs/calibration.md)\n"
       << "# session: " << input << "\n"
       << "# " << r.poses << " poses, largest rotation between two " << std::setprecision(1) << r.max_angle_deg
       << " deg, condition " << std::setprecision(2) << r.condition << std::setprecision(4)
       << ", residual RMS " << r.rms_mm << " mm (max " << r.max_residual_mm << " at pose " << r.worst_pose << ")\n"
       << "# sigma: x " << r.tcp_sigma_mm[0] << " y " << r.tcp_sigma_mm[1] << " z " << r.tcp_sigma_mm[2]
       << " mm; point (base) " << r.p_base_pivot_mm.x() << " " << r.p_base_pivot_mm.y() << " "
       << r.p_base_pivot_mm.z() << " mm\n";
  if (check)
    yaml << "# held-out: " << check->poses << " poses, RMS " << check->rms_mm << " mm (max " << check->max_mm << ")\n";
  yaml << "# a b c are not measured by a pivot: kept from " << orientation_from << "\n"
       << "# Paste into the cell file's gripper section.\n"
       << "gripper:\n  T_flange_tcp: " << frame_yaml(tcp) << "\n";
  write_text(output, yaml.str());

  std::optional<double> truth_error;
  if (s.true_T_flange_tcp)
    truth_error = (r.p_flange_tcp_mm - to_isometry(*s.true_T_flange_tcp).translation()).norm();
  if (args.has("--json")) {
    json j{{"T_flange_tcp", {{"x", tcp.x_mm}, {"y", tcp.y_mm}, {"z", tcp.z_mm},
                             {"a", tcp.a_deg}, {"b", tcp.b_deg}, {"c", tcp.c_deg}}},
           {"sigma_mm", r.tcp_sigma_mm},
           {"pivot_base_mm", {r.p_base_pivot_mm.x(), r.p_base_pivot_mm.y(), r.p_base_pivot_mm.z()}},
           {"pivot_sigma_mm", r.pivot_sigma_mm},
           {"residual_mm", r.residual_mm},
           {"rms_mm", r.rms_mm},
           {"max_residual_mm", r.max_residual_mm},
           {"worst_pose", r.worst_pose},
           {"condition", r.condition},
           {"max_angle_deg", r.max_angle_deg},
           {"poses", r.poses},
           {"output", output}};
    if (check) j["holdout"] = {{"poses", check->poses}, {"rms_mm", check->rms_mm}, {"max_mm", check->max_mm}};
    if (truth_error) j["truth_error_mm"] = *truth_error;
    std::cout << j.dump() << "\n";
  } else {
    std::cout << describe(r);
    if (check)
      std::cout << "held-out: " << check->poses << " poses, RMS " << check->rms_mm << " mm (max "
                << check->max_mm << ")\n";
    if (truth_error) std::cout << "against the session's true TCP (simulation): " << *truth_error << " mm\n";
    std::cout << "wrote " << output << "\n";
  }
  return kExitOk;
}

int run(std::span<const std::string> raw) {
  const Args args(raw,
                  {"--input", "-o", "--config", "--holdout", "--max-condition", "--max-rms", "--simulate",
                   "--seed", "--poses", "--tilt-deg", "--touch-error-mm", "--robot-error-mm",
                   "--robot-error-deg", "--offset-mm"},
                  {"--json"});
  if (is_simulate_form(args)) return simulate(args);
  for (const char* f : {"--seed", "--poses", "--tilt-deg", "--touch-error-mm", "--robot-error-mm",
                        "--robot-error-deg", "--offset-mm"})
    if (args.has(f)) throw UsageError(std::string(f) + " belongs to --simulate");
  return calibrate(args);
}

const CommandRegistration registration{
    "calibrate-tcp",
    "fit gripper.T_flange_tcp to pivot poses (--input S.json -o tcp.yaml), or --simulate S.json",
    &run};

}  // namespace
}  // namespace pelletcell::cli
