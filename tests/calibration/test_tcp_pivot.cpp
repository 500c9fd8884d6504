// TCP by the pivot method against simulator truth: the simulated session knows the true
// T_flange_tcp and the touched point; the fit must find them within its own covariance, predict
// poses it never saw, and refuse pose sets that do not constrain the TCP.
#include <catch2/catch.hpp>

#include <cmath>

#include "core/calibration/tcp_pivot.h"
#include "core/calibration/tcp_session_json.h"
#include "core/common/error.h"
#include "sim_hal/calibration/tcp_session_sim.h"
#include "tests/calibration/refusal.h"

using namespace pelletcell;

namespace {

// config/sim-cell.yaml's gripper.T_flange_tcp.
const KukaFrame kNominal{80, 0, 150, 0, 0, 0};

Eigen::Vector3d tcp_of(const KukaFrame& f) { return to_isometry(f).translation(); }

double tcp_sigma_norm(const TcpPivotResult& r) {
  return std::sqrt(r.tcp_sigma_mm[0] * r.tcp_sigma_mm[0] + r.tcp_sigma_mm[1] * r.tcp_sigma_mm[1] +
                   r.tcp_sigma_mm[2] * r.tcp_sigma_mm[2]);
}

std::string refusal(const std::vector<Eigen::Isometry3d>& poses, const TcpPivotOptions& o = {}) {
  return test::refusal_of([&] { calibrate_tcp_pivot(poses, o); });
}

}  // namespace

TEST_CASE("TCP pivot: the simulated session touches the point with the true TCP", "[calibration][tcp]") {
  TcpSessionPlan plan;
  plan.touch_error_mm = 0;
  const KukaFrame truth = offset_tcp(kNominal, 2.0, 1);
  CHECK((tcp_of(truth) - tcp_of(kNominal)).norm() == Approx(2.0).epsilon(1e-12));
  const auto s = simulate_tcp_session(truth, plan, 1);
  REQUIRE(s.T_base_flange.size() == 8);
  for (std::size_t i = 0; i < s.T_base_flange.size(); ++i) {
    CHECK((s.T_base_flange[i] * tcp_of(truth) - plan.pivot_base_mm).norm() < 1e-9);
    // Tool axis (+z of the TCP, out of the cup) points down, tilted as planned (the first straight).
    const double tilt = rad_to_deg(std::acos(-s.T_base_tcp[i].linear().col(2).z()));
    CHECK(tilt == Approx(i == 0 ? 0.0 : plan.tilt_deg).margin(1e-6));
  }
}

TEST_CASE("TCP pivot: exact poses give the exact TCP and point", "[calibration][tcp]") {
  TcpSessionPlan plan;
  plan.touch_error_mm = 0;
  for (const int poses : {4, 8}) {
    plan.poses = poses;
    const KukaFrame truth = offset_tcp(kNominal, 2.0, 3);
    const auto s = simulate_tcp_session(truth, plan, 3);
    const auto r = calibrate_tcp_pivot(s.T_base_flange);
    INFO(describe(r));
    CHECK((r.p_flange_tcp_mm - tcp_of(truth)).norm() < 1e-9);
    CHECK((r.p_base_pivot_mm - plan.pivot_base_mm).norm() < 1e-9);
    CHECK(r.rms_mm < 1e-9);
    CHECK(r.residual_mm.size() == static_cast<std::size_t>(poses));
    CHECK(r.max_angle_deg > 30);
  }
}

TEST_CASE("TCP pivot: with touch and robot noise the error stays within the covariance", "[calibration][tcp]") {
  // Touch 0.02 mm per axis, robot 0.03 mm / 0.01 deg per axis; 8 poses tilted 30 deg.
  TcpSessionPlan plan;
  plan.touch_error_mm = 0.02;
  plan.flange_error_mm = 0.03;
  plan.flange_error_deg = 0.01;
  double sum_ratio2 = 0, max_err = 0, sum_sigma = 0;
  const int seeds = 200;
  int beyond_3 = 0;
  for (int seed = 1; seed <= seeds; ++seed) {
    const KukaFrame truth = offset_tcp(kNominal, 2.0, static_cast<std::uint64_t>(seed));
    const auto s = simulate_tcp_session(truth, plan, static_cast<std::uint64_t>(seed));
    const auto r = calibrate_tcp_pivot(s.T_base_flange);
    const double err = (r.p_flange_tcp_mm - tcp_of(truth)).norm();
    const double sig = tcp_sigma_norm(r);
    max_err = std::max(max_err, err);
    sum_sigma += sig;
    sum_ratio2 += err * err / (sig * sig);
    if (err > 3 * sig) ++beyond_3;
    CHECK(err < 4 * sig);
    CHECK((r.p_base_pivot_mm - plan.pivot_base_mm).norm() < 0.2);
  }
  INFO("max error " << max_err << " mm, mean sigma " << sum_sigma / seeds << " mm, mean (err/sigma)^2 "
                    << sum_ratio2 / seeds << ", beyond 3 sigma " << beyond_3);
  // |e|^2 / trace(cov) averages 1 when the covariance is honest (its sigma is estimated from 18
  // degrees of freedom, so a few above 3 sigma are expected).
  CHECK(sum_ratio2 / seeds > 0.5);
  CHECK(sum_ratio2 / seeds < 2.0);
  CHECK(beyond_3 <= seeds / 20);
  CHECK(max_err < 0.15);
}

TEST_CASE("TCP pivot: held-out poses are predicted, the nominal TCP mispredicts them", "[calibration][tcp]") {
  TcpSessionPlan plan;
  plan.touch_error_mm = 0.02;
  TcpSessionPlan other = plan;  // other orientations, same point
  other.poses = 6;
  other.tilt_deg = 20;
  other.roll_step_deg = 41;
  for (const std::uint64_t seed : {2u, 5u, 9u}) {
    const KukaFrame truth = offset_tcp(kNominal, 2.0, seed);
    const auto fit = simulate_tcp_session(truth, plan, seed);
    const auto held = simulate_tcp_session(truth, other, seed + 100);
    const auto r = calibrate_tcp_pivot(fit.T_base_flange);
    const auto p = check_tcp_prediction(r.p_flange_tcp_mm, r.p_base_pivot_mm, held.T_base_flange);
    INFO("held-out RMS " << p.rms_mm << " max " << p.max_mm);
    CHECK(p.poses == 6);
    // The held-out tip misses by its own touch error (0.02 per axis: 0.035 mm in 3D) plus what
    // the fit got wrong.
    CHECK(p.rms_mm < 0.07);
    // The nominal TCP, 2 mm off, with the point where those poses put it on average: the tilted
    // poses scatter by ~ 2 mm * sin(20 deg).
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const auto& T : held.T_base_flange) mean += T * tcp_of(kNominal);
    mean /= static_cast<double>(held.T_base_flange.size());
    CHECK(check_tcp_prediction(tcp_of(kNominal), mean, held.T_base_flange).rms_mm > 0.3);
  }
}

TEST_CASE("TCP pivot: pose sets that do not constrain the TCP are refused", "[calibration][tcp]") {
  TcpSessionPlan plan;
  plan.touch_error_mm = 0.01;
  const KukaFrame truth = offset_tcp(kNominal, 2.0, 4);
  const auto s = simulate_tcp_session(truth, plan, 4);
  // Three poses.
  const std::vector<Eigen::Isometry3d> three(s.T_base_flange.begin(), s.T_base_flange.begin() + 3);
  CHECK(refusal(three).find("at least 4 poses") != std::string::npos);
  // One orientation only: the TCP trades against the point in every direction.
  TcpSessionPlan same = plan;
  same.tilt_deg = 0;
  same.roll_step_deg = 0;
  CHECK(refusal(simulate_tcp_session(truth, same, 4).T_base_flange).find("too alike (condition infinite") !=
        std::string::npos);
  // Tilted about one horizontal axis only (base y): the TCP along the flange axis that stays
  // parallel to base y is free. The message names it (flange y here: tool down = Rx(180)).
  std::vector<Eigen::Isometry3d> one_axis;
  for (const double deg : {-30.0, -10.0, 10.0, 30.0, 20.0}) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = Eigen::AngleAxisd(deg_to_rad(deg), Eigen::Vector3d::UnitY()).toRotationMatrix() *
                 Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitX()).toRotationMatrix();
    T.translation() = plan.pivot_base_mm - T.linear() * tcp_of(truth);
    one_axis.push_back(T);
  }
  const std::string axis_msg = refusal(one_axis);
  INFO(axis_msg);
  CHECK(axis_msg.find("too alike") != std::string::npos);
  CHECK(axis_msg.find("flange direction (0.00, 1.00, 0.00)") != std::string::npos);
  // Tilts of 3 deg: constrained in theory, condition above the limit.
  TcpSessionPlan small = plan;
  small.tilt_deg = 3;
  const auto small_s = simulate_tcp_session(truth, small, 4);
  CHECK(refusal(small_s.T_base_flange).find("too alike (condition") != std::string::npos);
  TcpPivotOptions loose;
  loose.max_condition = 1000;
  CHECK(calibrate_tcp_pivot(small_s.T_base_flange, loose).condition > 15);
  // A pose that touched another point 3 mm away: residuals above the limit, that pose named.
  auto missed = s.T_base_flange;
  missed[5].translation() += Eigen::Vector3d(3, 0, 0);
  const std::string miss_msg = refusal(missed);
  INFO(miss_msg);
  CHECK(miss_msg.find("worst pose 5") != std::string::npos);
  // Not finite: an error, not a refusal.
  auto nan = s.T_base_flange;
  nan[2].translation().x() = std::nan("");
  CHECK_THROWS_AS(calibrate_tcp_pivot(nan), GeometryError);
}

TEST_CASE("TCP pivot: the condition number follows the spread of the orientations", "[calibration][tcp]") {
  // The plan's 8 poses on a cone of half angle t: cond ~ 2.1 / t (t in rad; the bench measured
  // 2.07-2.16 for 5-45 deg), which is what the default limit of 15 (t ~ 8 deg) is built on.
  TcpSessionPlan plan;
  plan.touch_error_mm = 0;
  double last_cond = INFINITY;
  for (const double tilt : {5.0, 10.0, 20.0, 30.0, 45.0}) {
    plan.tilt_deg = tilt;
    TcpPivotOptions o;
    o.max_condition = 1e6;
    const auto r = calibrate_tcp_pivot(simulate_tcp_session(kNominal, plan, 1).T_base_flange, o);
    INFO("tilt " << tilt << " condition " << r.condition);
    CHECK(r.condition < last_cond);
    CHECK(r.condition * deg_to_rad(tilt) > 1.5);
    CHECK(r.condition * deg_to_rad(tilt) < 3.5);
    last_cond = r.condition;
  }
}

TEST_CASE("TCP session file: round trip and bad input", "[calibration][tcp]") {
  TcpSessionPlan plan;
  const auto sim = simulate_tcp_session(kNominal, plan, 1);
  TcpSession s;
  s.nominal_T_flange_tcp = kNominal;
  s.true_T_flange_tcp = KukaFrame{81, 1, 149, 0, 0, 0};
  s.true_pivot_base_mm = plan.pivot_base_mm;
  for (const auto& T : sim.T_base_flange) s.T_base_flange.push_back(to_kuka(T));
  const std::string text = format_tcp_session(s);
  const TcpSession p = parse_tcp_session(text, "t.json");
  REQUIRE(p.T_base_flange.size() == 8);
  CHECK(format_tcp_session(p) == text);
  for (std::size_t i = 0; i < 8; ++i) {
    CHECK(translation_distance_mm(to_isometry(p.T_base_flange[i]), sim.T_base_flange[i]) < 1e-9);
    CHECK(rotation_distance_deg(to_isometry(p.T_base_flange[i]), sim.T_base_flange[i]) < 1e-9);
  }
  REQUIRE(p.true_pivot_base_mm.has_value());
  CHECK((*p.true_pivot_base_mm - plan.pivot_base_mm).norm() == 0);

  auto error_of = [](const std::string& t) {
    try {
      parse_tcp_session(t, "t.json");
    } catch (const FileFormatError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  const std::string head = R"({"format": "pelletcell-tcp-calibration", "version": 1, )";
  CHECK(error_of("nope").find("not valid JSON") != std::string::npos);
  CHECK(error_of(R"({"format": "x", "version": 1, "poses": []})").find("format") != std::string::npos);
  CHECK(error_of(head + R"("poses": {}})").find("poses: expected an array") != std::string::npos);
  CHECK(error_of(head + R"("poses": [{"T_base_flange": {"x": 1, "y": 2, "z": 3, "a": 0, "b": "0", "c": 0}}]})")
            .find("poses[0].T_base_flange.b: expected a number") != std::string::npos);
  CHECK(error_of(head + R"("poses": [{"T_base_flange": {"x": 1, "y": 2, "z": 3, "a": 0, "b": 0}}]})")
            .find("poses[0].T_base_flange: missing key \"c\"") != std::string::npos);
  CHECK(error_of(head + R"("poses": [{"pose": {}}]})").find("poses[0]: unknown key \"pose\"") != std::string::npos);
  CHECK(error_of(head + R"("poses": [], "tool": 1})").find("top level: unknown key \"tool\"") != std::string::npos);
  CHECK(error_of(head + R"("poses": [], "true_pivot_base_mm": [1, 2]})").find("true_pivot_base_mm") !=
        std::string::npos);
}
