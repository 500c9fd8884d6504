#include "hal/kuka_rsi/rsi_move.h"

#include <spdlog/spdlog.h>

#include <atomic>
#include <chrono>
#include <memory>
#include <thread>

#include "core/common/error.h"
#include "core/motion/correction.h"
#include "core/motion/limits.h"
#include "core/motion/streamer.h"
#include "core/motion/trajectory.h"

namespace pelletcell::rsi {
namespace {

KukaFrame frame_of(const Six& v) { return {v[0], v[1], v[2], v[3], v[4], v[5]}; }
Six six_of(const KukaFrame& f) { return {f.x_mm, f.y_mm, f.z_mm, f.a_deg, f.b_deg, f.c_deg}; }
std::string seconds_text(double s) { return fmt::format("{:g} s", s); }

// Runs on the RSI thread: remembers where the session started and, once the planning thread
// has published a streamer for that session, sends its correction every cycle the robot takes
// (while it holds, the driver resends the last one and calls on_hold: the streamer waits).
class StreamingHandler : public RsiCycleHandler {
 public:
  void on_cycle(const RsiCycle& cycle, RsiCommand& command) noexcept override {
    if (cycle.cycle_in_session == 0) {
      for (std::size_t k = 0; k < 6; ++k) start_[k].store(cycle.telegram.actual_pose[k], std::memory_order_relaxed);
      start_session_.store(cycle.session, std::memory_order_release);
    }
    if (stop_.load(std::memory_order_relaxed)) command.stop = true;
    CorrectionStreamer* streamer = streamer_.load(std::memory_order_acquire);
    if (!streamer || cycle.session != streamer_session_.load(std::memory_order_relaxed)) return;
    command.cart_correction = six_of(streamer->next_cycle());
    if (streamer->state() == StreamerState::kFault) command.fault = "the correction streamer refused a cycle (limit)";
  }
  void on_hold(const RsiCycle&, RsiCommand& command) noexcept override {
    if (stop_.load(std::memory_order_relaxed)) command.stop = true;
  }

  std::uint64_t start_session() const { return start_session_.load(std::memory_order_acquire); }
  KukaFrame start_pose() const {
    Six s;
    for (std::size_t k = 0; k < 6; ++k) s[k] = start_[k].load(std::memory_order_relaxed);
    return frame_of(s);
  }
  void publish(CorrectionStreamer* streamer, std::uint64_t session) {
    streamer_session_.store(session, std::memory_order_relaxed);
    streamer_.store(streamer, std::memory_order_release);
  }
  void request_stop() { stop_.store(true); }

 private:
  std::array<std::atomic<double>, 6> start_{};
  std::atomic<std::uint64_t> start_session_{0};
  std::atomic<CorrectionStreamer*> streamer_{nullptr};
  std::atomic<std::uint64_t> streamer_session_{0};
  std::atomic<bool> stop_{false};
};

void check_link(const RsiDriver& driver, std::uint64_t session, int link_lost_cycles) {
  const RsiState state = driver.state();
  if (state == RsiState::faulted) throw DeviceError(driver.status().fault_message);
  if (state == RsiState::link_lost) {
    throw DeviceError("link lost: no telegram for " + std::to_string(link_lost_cycles) + " cycles");
  }
  if (session != 0 && driver.session() != session) throw DeviceError("the RSI session restarted during the move");
}

}  // namespace

RsiMoveResult run_rsi_move(const RsiMoveRequest& request, const std::function<void(std::uint16_t)>& on_listening) {
  using clock = std::chrono::steady_clock;
  const auto deadline = clock::now() + std::chrono::duration<double>(request.timeout_s);
  const auto timed_out = [&] { return clock::now() > deadline; };

  RobotSpec robot = request.robot;
  if (request.speed_mm_s > 0) {
    if (request.speed_mm_s > robot.max_speed_mm_s) {
      throw LimitError("--speed " + std::to_string(request.speed_mm_s) + " exceeds robot.max_speed_mm_s " +
                       std::to_string(robot.max_speed_mm_s));
    }
    robot.max_speed_mm_s = request.speed_mm_s;
  }
  if (request.accel_mm_s2 > 0) {
    if (request.accel_mm_s2 > robot.max_accel_mm_s2) {
      throw LimitError("--accel " + std::to_string(request.accel_mm_s2) + " exceeds robot.max_accel_mm_s2 " +
                       std::to_string(robot.max_accel_mm_s2));
    }
    robot.max_accel_mm_s2 = request.accel_mm_s2;
  }
  CartesianLimits limits = CartesianLimits::from(robot);
  limits.cycle_s = request.driver.cycle_ms / 1000.0;

  RsiDriver driver;
  StreamingHandler handler;
  std::unique_ptr<CorrectionStreamer> streamer;  // outlives the RSI thread (deactivate below)
  RsiDriverSettings driver_settings = request.driver;
  driver_settings.hold_while_late = robot.absolute_corrections;  // #RELATIVE increments are not held
  driver.configure(driver_settings);
  if (on_listening) on_listening(driver.bound_port());
  driver.activate(&handler);
  struct Deactivate {
    RsiDriver& d;
    ~Deactivate() { d.deactivate(); }
  } deactivate_on_exit{driver};

  spdlog::info("rsi-move: waiting for the robot on {}:{}", request.driver.listen_address, driver.bound_port());
  while (handler.start_session() == 0) {
    if (timed_out()) throw DeviceError("no robot telegram within " + seconds_text(request.timeout_s));
    check_link(driver, 0, request.driver.link_lost_cycles);
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  const std::uint64_t session = handler.start_session();
  RsiMoveResult result;
  result.rsi_start = handler.start_pose();
  const Eigen::Isometry3d T_base_start = to_isometry(result.rsi_start);
  const Eigen::Isometry3d T_base_target = apply_correction(T_base_start, request.offset);
  result.target = to_kuka(T_base_target);
  validate_target(T_base_target, T_base_start, limits);  // LimitError: refused, never clipped
  const auto trajectory = CartesianTrajectory::linear(T_base_start, T_base_target, limits);
  streamer = std::make_unique<CorrectionStreamer>(limits, T_base_start, limits.cycle_s, robot.absolute_corrections);
  streamer->start(trajectory);
  handler.publish(streamer.get(), session);
  spdlog::info("rsi-move: moving by {:.3f} mm / {:.3f} deg over {:.2f} s", trajectory.length_mm(),
               trajectory.angle_deg(), trajectory.duration_s());

  const auto error_now = [&](double& mm, double& deg) {
    const Eigen::Isometry3d T_base_actual = to_isometry(frame_of(driver.status().last_actual_pose));
    mm = translation_distance_mm(T_base_actual, T_base_target);
    deg = rotation_distance_deg(T_base_actual, T_base_target);
  };
  double error_mm = 0, error_deg = 0;
  while (true) {
    check_link(driver, session, request.driver.link_lost_cycles);
    if (timed_out()) throw DeviceError("the target was not reached within " + seconds_text(request.timeout_s));
    error_now(error_mm, error_deg);
    if (streamer->done() && error_mm <= request.tolerance_mm && error_deg <= request.tolerance_deg) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  const auto hold_end = clock::now() + std::chrono::duration<double>(request.hold_s);
  while (clock::now() < hold_end) {
    check_link(driver, session, request.driver.link_lost_cycles);
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  error_now(result.final_error_mm, result.final_error_deg);
  const RsiStatus status = driver.status();
  result.final_pose = frame_of(status.last_actual_pose);
  result.cycles = status.counters.replies;
  result.late_replies = status.counters.late_replies;
  result.max_delay = status.counters.max_delay;
  result.reply_latency = status.reply_latency;
  if (request.stop_cycles > 0) {
    handler.request_stop();
    const auto replies = status.counters.replies;
    const auto stop_deadline = clock::now() + std::chrono::milliseconds(request.stop_cycles * request.driver.cycle_ms * 3);
    while (driver.status().counters.replies < replies + static_cast<std::uint64_t>(request.stop_cycles) &&
           driver.state() == RsiState::active && clock::now() < stop_deadline) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  }
  return result;
}

}  // namespace pelletcell::rsi
