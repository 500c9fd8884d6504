// pelletctl calibrate-camera --input SESSION.json -o camera.yaml [--report REPORT.json]
//                            [--min-views N] [--max-rms PX] [--hand-eye] [--json]
// pelletctl calibrate-camera --simulate DIR [--config cell.yaml] [--views N] [--seed N]
//                            [--noise GREY] [--corners-noise PX] [--board-offset-mm MM]
//                            [--board-offset-deg DEG]
// Camera intrinsics and the fixed camera's pose T_base_camera from checkerboard views
// (docs/calibration.md). The first form finds the board in each view's image (or takes the
// corners the file gives), calibrates, and writes the cell file's camera keys as a YAML block and
// a JSON report (reprojection RMS, per-view errors, standard deviations). A view whose board is
// not found is left out and named; fewer than --min-views usable views is a refusal (exit 1).
// With --hand-eye the board's place on the flange is not taken from the file: T_base_camera and
// T_flange_board are both estimated from the flange poses and the camera's board poses (AX = ZB,
// core/calibration/board_hand_eye.h); the file's T_flange_board is only reported against.
// The second form writes DIR/session.json and DIR/view_NN.pgm rendered by the simulated camera
// of --config (its intrinsics and pose recorded as the truth), or with --corners-noise the
// projected corners plus Gaussian noise instead of images; --board-offset-* put the true board
// that far off the T_flange_board the session file gives (recorded as truth.T_flange_board).
#include <nlohmann/json.hpp>

#include <filesystem>
#include <iomanip>
#include <iostream>
#include <cmath>
#include <random>
#include <sstream>

#include "core/calibration/board_hand_eye.h"
#include "core/calibration/camera_calibration.h"
#include "core/calibration/camera_session_json.h"
#include "core/common/error.h"
#include "core/config/config_loader.h"
#include "hal/camera/image_files.h"
#include "sim_hal/calibration/camera_session_sim.h"
#include "sim_hal/calibration/sphere_session_sim.h"  // offset_mount
#include "tools/pelletctl/args.h"
#include "tools/pelletctl/calibrate_common.h"
#include "tools/pelletctl/command.h"

namespace pelletcell::cli {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

json frame_json(const KukaFrame& f) {
  return json{{"x", f.x_mm}, {"y", f.y_mm}, {"z", f.z_mm}, {"a", f.a_deg}, {"b", f.b_deg}, {"c", f.c_deg}};
}

int simulate(const Args& args) {
  const fs::path dir = *args.get("--simulate");
  const CellConfig config = load_cell_config(args.get("--config").value_or(default_config_path()));
  const auto seed = static_cast<std::uint64_t>(args.get_int("--seed", 1));
  BoardViewPlan plan;
  plan.views = static_cast<int>(args.get_int("--views", 10));
  if (plan.views < 1 || plan.views > 200) throw UsageError("--views must be 1..200");
  const double noise = args.get_double("--noise", 2.0);
  if (!(noise >= 0)) throw UsageError("--noise must be >= 0 grey levels");
  const auto corner_noise = args.get_double("--corners-noise");
  if (corner_noise && !(*corner_noise >= 0)) throw UsageError("--corners-noise must be >= 0 px");
  const double board_offset_mm = args.get_double("--board-offset-mm", 0);
  const double board_offset_deg = args.get_double("--board-offset-deg", 0);
  if (!(board_offset_mm >= 0 && board_offset_deg >= 0))
    throw UsageError("--board-offset-mm and --board-offset-deg must be >= 0");
  const sim::CameraModel camera = sim::camera_model_from(config.camera);
  const CheckerboardTarget board;
  fs::create_directories(dir);

  CameraSession s;
  s.width_px = camera.width_px;
  s.height_px = camera.height_px;
  s.board = {board.inner_cols, board.inner_rows, board.square_mm};
  // The board on the flange face, its centre on the flange axis 10 mm out: the flange pose is
  // what the robot reports, the board pose follows through T_flange_board.
  const KukaFrame flange_board{-board.square_mm * (board.inner_cols - 1) / 2,
                               -board.square_mm * (board.inner_rows - 1) / 2, 10, 0, 0, 0};
  s.T_flange_board = flange_board;
  CameraSessionTruth truth{camera.fx_px, camera.fy_px, camera.cx_px, camera.cy_px,
                           config.camera.T_base_camera, std::nullopt};
  // The board truly held off the drawing's place: the flange poses follow the true one.
  KukaFrame true_flange_board = flange_board;
  if (board_offset_mm > 0 || board_offset_deg > 0) {
    true_flange_board = offset_mount(flange_board, board_offset_mm, board_offset_deg, seed);
    truth.T_flange_board = true_flange_board;
  }
  s.truth = truth;
  const Eigen::Isometry3d T_board_flange = to_isometry(true_flange_board).inverse();
  if (corner_noise) {
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> g(0, *corner_noise);
    for (const auto& T : plan_board_views(camera, board, plan, seed)) {
      CameraSessionView v;
      for (int j = 0; j < board.inner_rows; ++j)
        for (int i = 0; i < board.inner_cols; ++i) {
          const auto p = sim::project(camera, T * checkerboard_corner_board(board, i, j));
          if (!p) throw GeometryError("simulated view: a corner behind the camera");
          v.corners_px.emplace_back(p->x() + g(rng), p->y() + g(rng));
        }
      v.T_base_flange = to_kuka(T * T_board_flange);
      s.views.push_back(std::move(v));
    }
  } else {
    int k = 0;
    for (auto& view : simulate_camera_views(camera, board, plan, noise, seed)) {
      std::ostringstream name;
      name << "view_" << std::setw(2) << std::setfill('0') << k++ << ".pgm";
      camera::CameraFrame frame;
      frame.width = camera.width_px;
      frame.height = camera.height_px;
      frame.pixels = std::move(view.image);
      camera::write_image_file((dir / name.str()).string(), frame);
      CameraSessionView v;
      v.image = name.str();
      v.T_base_flange = to_kuka(view.T_base_board * T_board_flange);
      s.views.push_back(std::move(v));
    }
  }
  const fs::path session = dir / "session.json";
  write_text(session.string(), format_camera_session(s));
  std::cout << "wrote " << session.string() << ": " << s.views.size()
            << (corner_noise ? " views of corners" : " views (images)") << ", true camera fx "
            << camera.fx_px << " fy " << camera.fy_px << " cx " << camera.cx_px << " cy "
            << camera.cy_px << " T_base_camera " << frame_yaml(config.camera.T_base_camera) << "\n";
  return kExitOk;
}

struct Rejected {
  std::size_t index;
  std::string source, reason;
};

int calibrate(const Args& args) {
  const std::string input = args.require("--input");
  const std::string output = args.require("-o");
  const auto report_path = args.get("--report");
  CameraCalibrationOptions options;
  options.min_views = static_cast<int>(args.get_int("--min-views", options.min_views));
  if (options.min_views < 3) throw UsageError("--min-views must be >= 3");
  options.max_rms_px = args.get_positive("--max-rms", options.max_rms_px, "number of px");
  const CameraSession s = parse_camera_session(read_text(input), input);
  const fs::path base_dir = fs::path(input).parent_path();
  const bool hand_eye = args.has("--hand-eye");
  if (hand_eye)
    for (std::size_t i = 0; i < s.views.size(); ++i)
      if (!s.views[i].T_base_flange)
        throw FileFormatError(input + ": views[" + std::to_string(i) +
                              "]: --hand-eye needs the flange pose (T_base_flange) of every view");

  std::vector<CameraView> views;
  std::vector<std::size_t> view_index;  // session index of each used view
  std::vector<std::string> view_source;
  std::vector<Rejected> rejected;
  for (std::size_t i = 0; i < s.views.size(); ++i) {
    const CameraSessionView& v = s.views[i];
    CameraView cv;
    cv.T_base_board = view_T_base_board(s, v);
    std::string source = "views[" + std::to_string(i) + "] corners";
    if (!v.image.empty()) {
      const fs::path path = fs::path(v.image).is_absolute() ? fs::path(v.image) : base_dir / v.image;
      source = v.image;
      const camera::CameraFrame frame = camera::read_image_file(path.string());
      if (frame.width != s.width_px || frame.height != s.height_px)
        throw FileFormatError(path.string() + ": " + std::to_string(frame.width) + " x " +
                              std::to_string(frame.height) + " px, the session says " +
                              std::to_string(s.width_px) + " x " + std::to_string(s.height_px));
      auto corners = find_checkerboard_corners(frame.pixels, frame.width, frame.height, s.board);
      if (!corners) {
        std::cerr << "pelletctl calibrate-camera: " << v.image << ": board (" << s.board.inner_cols
                  << " x " << s.board.inner_rows << " inner corners) not found; view left out\n";
        rejected.push_back({i, v.image, "board not found"});
        continue;
      }
      cv.corners_px = std::move(*corners);
    } else {
      cv.corners_px = v.corners_px;
    }
    views.push_back(std::move(cv));
    view_index.push_back(i);
    view_source.push_back(source);
  }
  if (static_cast<int>(views.size()) < options.min_views) {
    std::string names;
    for (const auto& r : rejected) names += (names.empty() ? "" : ", ") + r.source;
    throw CalibrationRefused("camera calibration needs at least " + std::to_string(options.min_views) +
                             " usable views, got " + std::to_string(views.size()) + " of " +
                             std::to_string(s.views.size()) +
                             (rejected.empty() ? std::string() : " (board not found in " + names + ")"));
  }
  const CameraCalibrationResult r = calibrate_camera_checkerboard(views, s.board, s.width_px, s.height_px, options);
  // The pose that is written and the per-view poses its spread is judged on: from the file's
  // T_flange_board, or with --hand-eye from the estimated one (A_i X B_i^-1 per view).
  Eigen::Isometry3d T_base_camera = r.T_base_camera;
  std::vector<Eigen::Isometry3d> view_T_base_camera = r.view_T_base_camera;
  std::optional<BoardHandEyeResult> he;
  if (hand_eye) {
    std::vector<Eigen::Isometry3d> A;
    for (const std::size_t i : view_index) A.push_back(to_isometry(*s.views[i].T_base_flange));
    const double w = s.board.square_mm * (s.board.inner_cols - 1), h = s.board.square_mm * (s.board.inner_rows - 1);
    he = calibrate_board_hand_eye(A, r.view_T_camera_board,
                                  {{0, 0, 0}, {w, 0, 0}, {0, h, 0}, {w, h, 0}, {w / 2, h / 2, 0}});
    T_base_camera = he->T_base_camera;
    for (std::size_t k = 0; k < A.size(); ++k)
      view_T_base_camera[k] = A[k] * he->T_flange_board * r.view_T_camera_board[k].inverse();
  }
  const KukaFrame camera_pose = to_kuka(T_base_camera);
  double spread_mm = 0, spread_deg = 0;
  for (const auto& T : view_T_base_camera) {
    spread_mm = std::max(spread_mm, translation_distance_mm(T, T_base_camera));
    spread_deg = std::max(spread_deg, rotation_distance_deg(T, T_base_camera));
  }

  json report{{"fx_px", r.fx_px}, {"fy_px", r.fy_px}, {"cx_px", r.cx_px}, {"cy_px", r.cy_px},
              {"sigma_px", {{"fx", r.sigma_px[0]}, {"fy", r.sigma_px[1]}, {"cx", r.sigma_px[2]}, {"cy", r.sigma_px[3]}}},
              {"distortion", {{"k1", r.distortion[0]}, {"k2", r.distortion[1]}, {"p1", r.distortion[2]},
                              {"p2", r.distortion[3]}, {"k3", r.distortion[4]}}},
              {"rms_px", r.rms_px}, {"T_base_camera", frame_json(camera_pose)},
              {"pose_spread_mm", spread_mm}, {"pose_spread_deg", spread_deg},
              {"views_used", r.views}, {"views_in_session", s.views.size()}};
  // Per-view standard error of the mean pose from the scatter of the views' own poses (they
  // share the intrinsics, so this under-states what a focal length error does; see the docs).
  double scatter_mm2 = 0, scatter_deg2 = 0;
  json per_view = json::array();
  for (std::size_t k = 0; k < views.size(); ++k) {
    const double dmm = translation_distance_mm(view_T_base_camera[k], T_base_camera);
    const double ddeg = rotation_distance_deg(view_T_base_camera[k], T_base_camera);
    scatter_mm2 += dmm * dmm;
    scatter_deg2 += ddeg * ddeg;
    per_view.push_back({{"index", view_index[k]}, {"source", view_source[k]},
                        {"rms_px", k < r.view_rms_px.size() ? r.view_rms_px[k] : 0.0},
                        {"pose_deviation_mm", dmm}, {"pose_deviation_deg", ddeg},
                        // The board as this view saw it: what a camera-laser session's
                        // T_camera_board is (calibrate-camera-laser).
                        {"T_camera_board", frame_json(to_kuka(r.view_T_camera_board[k]))}});
  }
  const double n = static_cast<double>(views.size());
  const double se_mm = std::sqrt(scatter_mm2 / (n - 1) / n), se_deg = std::sqrt(scatter_deg2 / (n - 1) / n);
  report["pose_standard_error"] = {{"mm", se_mm}, {"deg", se_deg}};
  report["views"] = std::move(per_view);
  json rej = json::array();
  for (const auto& x : rejected) rej.push_back({{"index", x.index}, {"source", x.source}, {"reason", x.reason}});
  report["views_rejected"] = std::move(rej);
  if (he) {
    report["hand_eye"] = {
        {"T_flange_board", frame_json(he->board_pose)},
        {"T_base_camera", frame_json(he->camera_pose)},
        {"board_sigma_mm", he->board_sigma_mm}, {"board_sigma_deg", he->board_sigma_deg},
        {"camera_sigma_mm", he->camera_sigma_mm}, {"camera_sigma_deg", he->camera_sigma_deg},
        {"rms_mm", he->rms_mm}, {"pose_rms_mm", he->pose_rms_mm}, {"worst_view", view_index[static_cast<std::size_t>(he->worst_pose)]},
        {"max_rotation_deg", he->max_rotation_deg}, {"second_axis_deg", he->second_axis_deg},
        {"closed_form", {{"T_flange_board", frame_json(to_kuka(he->closed_form_T_flange_board))},
                         {"T_base_camera", frame_json(to_kuka(he->closed_form_T_base_camera))}}}};
    if (s.T_flange_board) {
      const Eigen::Isometry3d T = to_isometry(*s.T_flange_board);
      report["hand_eye"]["session_T_flange_board_difference"] = {
          {"mm", translation_distance_mm(he->T_flange_board, T)}, {"deg", rotation_distance_deg(he->T_flange_board, T)}};
    }
  }
  if (s.truth) {
    const Eigen::Isometry3d T = to_isometry(s.truth->T_base_camera);
    report["truth_error"] = {{"fx_px", r.fx_px - s.truth->fx_px}, {"fy_px", r.fy_px - s.truth->fy_px},
                             {"cx_px", r.cx_px - s.truth->cx_px}, {"cy_px", r.cy_px - s.truth->cy_px},
                             {"mm", translation_distance_mm(T_base_camera, T)},
                             {"deg", rotation_distance_deg(T_base_camera, T)}};
    if (he) {
      const Eigen::Isometry3d B = to_isometry(s.truth->T_flange_board.value_or(*s.T_flange_board));
      report["truth_error"]["board_mm"] = translation_distance_mm(he->T_flange_board, B);
      report["truth_error"]["board_deg"] = rotation_distance_deg(he->T_flange_board, B);
    }
  }
  report["output"] = output;

  std::ostringstream yaml;
  yaml << std::fixed << std::setprecision(3)
       << "# Camera from `pelletctl calibrate-camera` (checkerboard, docs/calibration.md)\n"
       << "# session: " << input << "\n"
       << "# " << r.views << " of " << s.views.size() << " views, reprojection RMS " << r.rms_px
       << " px; sigma fx " << r.sigma_px[0] << " fy " << r.sigma_px[1] << " cx " << r.sigma_px[2]
       << " cy " << r.sigma_px[3] << " px\n"
       << "# T_base_camera: largest per-view deviation " << spread_mm << " mm / "
       << spread_deg << " deg, standard error " << std::setprecision(4) << se_mm << " mm / "
       << se_deg << " deg\n"
       << std::setprecision(5) << "# distortion (the cell file has none; large values mean a lens to correct): k1 "
       << r.distortion[0] << " k2 " << r.distortion[1] << " p1 " << r.distortion[2] << " p2 "
       << r.distortion[3] << "\n";
  if (he)
    yaml << std::setprecision(4) << "# T_base_camera by the board-on-flange hand-eye (AX = ZB): sigma " << he->camera_sigma_mm
         << " mm / " << he->camera_sigma_deg << " deg, board points RMS " << he->rms_mm << " mm (worst view "
         << view_index[static_cast<std::size_t>(he->worst_pose)] << "), largest rotation between two views "
         << std::setprecision(1) << he->max_rotation_deg << " deg, about a second axis " << he->second_axis_deg
         << " deg RMS\n"
         << std::setprecision(4) << "# the board on the flange (for the session file): T_flange_board: "
         << frame_yaml(he->board_pose) << ", sigma " << he->board_sigma_mm << " mm / " << he->board_sigma_deg << " deg\n";
  yaml << "# Paste into the cell file's camera section.\n"
       << std::setprecision(3) << "camera:\n  fx_px: " << r.fx_px << "\n  fy_px: " << r.fy_px
       << "\n  cx_px: " << r.cx_px << "\n  cy_px: " << r.cy_px
       << "\n  T_base_camera: " << frame_yaml(camera_pose) << "\n";
  write_text(output, yaml.str());
  if (report_path) write_text(*report_path, report.dump(2) + "\n");

  if (args.has("--json")) {
    std::cout << report.dump() << "\n";
  } else {
    std::cout << std::fixed << std::setprecision(3) << r.views << " views (" << rejected.size()
              << " left out): fx " << r.fx_px << " fy " << r.fy_px << " cx " << r.cx_px << " cy "
              << r.cy_px << " px (sigma " << r.sigma_px[0] << " " << r.sigma_px[1] << " "
              << r.sigma_px[2] << " " << r.sigma_px[3] << "), RMS " << r.rms_px << " px\n"
              << "T_base_camera " << frame_yaml(camera_pose) << (he ? " (hand-eye)" : "") << ", per-view spread "
              << spread_mm << " mm / " << spread_deg << " deg\n";
    if (he) std::cout << "T_flange_board " << frame_yaml(he->board_pose) << ", board points RMS " << he->rms_mm << " mm\n";
    if (s.truth)
      std::cout << "against the session's truth (simulation): " << report["truth_error"].dump() << "\n";
    std::cout << "wrote " << output << (report_path ? " and " + *report_path : std::string()) << "\n";
  }
  return kExitOk;
}

int run(std::span<const std::string> raw) {
  const Args args(raw,
                  {"--input", "-o", "--report", "--min-views", "--max-rms", "--simulate", "--config",
                   "--views", "--seed", "--noise", "--corners-noise", "--board-offset-mm", "--board-offset-deg"},
                  {"--json", "--hand-eye"});
  if (is_simulate_form(args)) {
    if (args.has("--hand-eye")) throw UsageError("--hand-eye belongs to --input");
    return simulate(args);
  }
  for (const char* f : {"--config", "--views", "--seed", "--noise", "--corners-noise", "--board-offset-mm",
                        "--board-offset-deg"})
    if (args.has(f)) throw UsageError(std::string(f) + " belongs to --simulate");
  return calibrate(args);
}

const CommandRegistration registration{
    "calibrate-camera",
    "camera intrinsics + T_base_camera from checkerboard views (--input S.json -o camera.yaml), or --simulate DIR",
    &run};

}  // namespace
}  // namespace pelletcell::cli
