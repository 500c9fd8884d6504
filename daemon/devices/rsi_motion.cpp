#include "daemon/devices/rsi_motion.h"

#include <spdlog/spdlog.h>

#include <array>
#include <chrono>
#include <cmath>
#include <mutex>
#include <thread>

#include "core/common/error.h"
#include "core/geometry/kuka.h"
#include "core/motion/correction.h"
#include "core/motion/streamer.h"

namespace pelletcell::devices {
namespace {

using Clock = std::chrono::steady_clock;

rsi::Six six_of(const KukaFrame& f) { return {f.x_mm, f.y_mm, f.z_mm, f.a_deg, f.b_deg, f.c_deg}; }
KukaFrame frame_of(const rsi::Six& v) { return {v[0], v[1], v[2], v[3], v[4], v[5]}; }
Clock::time_point after_s(double s) {
  return Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
}
std::string pose_text(const Eigen::Isometry3d& T) {
  const KukaFrame f = to_kuka(T);
  return fmt::format("{{X {:.2f} Y {:.2f} Z {:.2f} A {:.2f} B {:.2f} C {:.2f}}}", f.x_mm, f.y_mm, f.z_mm, f.a_deg,
                     f.b_deg, f.c_deg);
}

// Runs on the RSI thread. The published streamer is named by one atomic word: session << 1 | slot.
class MotionHandler final : public rsi::RsiCycleHandler {
 public:
  void on_cycle(const rsi::RsiCycle& cycle, rsi::RsiCommand& command) noexcept override {
    const rsi::RobTelegram& t = cycle.telegram;
    if (cycle.cycle_in_session == 0) begin_session(cycle);
    note_delay(t);
    command.fault = nullptr;
    if (joined_session_.load(std::memory_order_relaxed) == cycle.session) {
      // Not our session: keep the correction in force (no step) and ask the controller to end it.
      command.cart_correction = held_;
      command.stop = true;
      if (probe_) probe_->on_cycle(cycle, command);
      return;
    }
    const std::uint64_t ready = ready_.load(std::memory_order_acquire);
    CorrectionStreamer* streamer = (ready >> 1) == cycle.session ? slots_[ready & 1].load(std::memory_order_acquire) : nullptr;
    if (streamer) {
      command.cart_correction = six_of(streamer->next_cycle());
      if (streamer->state() == StreamerState::kFault) command.fault = "the correction streamer refused a cycle (limit)";
    } else {
      command.cart_correction = {};  // no streamer for this session yet: hold still
    }
    command.stop = end_session_.load(std::memory_order_relaxed);
    if (probe_) probe_->on_cycle(cycle, command);
  }
  // The robot did not take our last correction: the driver resends it and the streamer waits.
  void on_hold(const rsi::RsiCycle& cycle, rsi::RsiCommand& command) noexcept override {
    in_time_run_.store(0, std::memory_order_relaxed);
    command.stop = end_session_.load(std::memory_order_relaxed) ||
                   joined_session_.load(std::memory_order_relaxed) == cycle.session;
    if (probe_) probe_->on_hold(cycle, command);
  }

  std::uint64_t start_session() const { return start_session_.load(std::memory_order_acquire); }
  rsi::Six start_pose() const {
    rsi::Six pose;
    for (std::size_t k = 0; k < 6; ++k) pose[k] = start_pose_[k].load(std::memory_order_relaxed);
    return pose;
  }
  std::int64_t start_delay() const { return start_delay_.load(std::memory_order_relaxed); }
  bool joined(std::uint64_t session) const { return joined_session_.load(std::memory_order_relaxed) == session; }
  // Telegrams in a row of `session` that reported no late reply (0 for another session).
  std::uint64_t in_time_run(std::uint64_t session) const {
    return start_session() == session ? in_time_run_.load(std::memory_order_relaxed) : 0;
  }
  // Session thread: fill the spare slot, then name it.
  void publish(std::uint64_t session, int slot, CorrectionStreamer* streamer) {
    slots_[static_cast<std::size_t>(slot)].store(streamer, std::memory_order_release);
    ready_.store(session << 1 | static_cast<std::uint64_t>(slot), std::memory_order_release);
  }
  void reset() {  // only while the RSI thread is stopped
    ready_.store(0);
    start_session_.store(0);
    joined_session_.store(0);
    in_time_run_.store(0);
    for (auto& slot : slots_) slot.store(nullptr);
  }
  void set_end_session(bool end) { end_session_.store(end, std::memory_order_relaxed); }
  void set_probe(rsi::RsiCycleHandler* probe) { probe_ = probe; }
  void set_rsi_start(const Eigen::Isometry3d& T_base_rsi_start, bool absolute) {  // only while stopped
    T_base_rsi_start_ = T_base_rsi_start;
    absolute_ = absolute;
  }

 private:
  void begin_session(const rsi::RsiCycle& cycle) noexcept {
    const rsi::RobTelegram& t = cycle.telegram;
    for (std::size_t k = 0; k < 6; ++k) start_pose_[k].store(t.actual_pose[k], std::memory_order_relaxed);
    // A session the controller switched on for us starts with Delay 0, plus one for every
    // telegram of it we read late and skipped (a first read after a stall answers the newest).
    // One whose first telegram reports more late replies than that ran before we heard it, and
    // its correction in force is unknown to us but for the setpoint: with every session starting
    // at robot.rsi_start (the KRL program), it is the correction from there to RSol. Answering
    // zero instead would command a jump back.
    const bool joined = t.has_delay && t.delay > static_cast<std::int64_t>(cycle.unanswered_before);
    if (joined) {
      const rsi::Six& at = t.has_setpoint_pose ? t.setpoint_pose : t.actual_pose;
      held_ = absolute_ ? six_of(correction_between(T_base_rsi_start_, to_isometry(frame_of(at)))) : rsi::Six{};
    }
    start_delay_.store(t.has_delay ? t.delay : 0, std::memory_order_relaxed);
    joined_session_.store(joined ? cycle.session : 0, std::memory_order_relaxed);
    in_time_run_.store(0, std::memory_order_relaxed);
    start_session_.store(cycle.session, std::memory_order_release);
  }
  void note_delay(const rsi::RobTelegram& t) noexcept {
    if (t.has_delay && t.delay > 0) {
      in_time_run_.store(0, std::memory_order_relaxed);
    } else {
      in_time_run_.store(in_time_run_.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
    }
  }

  std::array<std::atomic<double>, 6> start_pose_{};
  std::atomic<std::uint64_t> start_session_{0};
  std::atomic<std::int64_t> start_delay_{0};
  std::atomic<std::uint64_t> joined_session_{0};
  std::atomic<std::uint64_t> in_time_run_{0};
  std::atomic<std::uint64_t> ready_{0};
  std::array<std::atomic<CorrectionStreamer*>, 2> slots_{};
  std::atomic<bool> end_session_{false};
  rsi::RsiCycleHandler* probe_ = nullptr;
  Eigen::Isometry3d T_base_rsi_start_ = Eigen::Isometry3d::Identity();
  bool absolute_ = true;
  rsi::Six held_{};  // RSI thread only
};

}  // namespace

struct RsiMotion::Impl {
  RsiMotionSettings settings;
  CartesianLimits limits;
  rsi::RsiDriver driver;
  MotionHandler handler;
  bool configured = false;
  std::atomic<bool> active{false};
  std::atomic<bool> quit{false};
  std::thread session_thread;

  // Non-real-time side: the session thread and the moving thread meet here.
  mutable std::mutex mutex;
  std::array<std::unique_ptr<CorrectionStreamer>, 2> slots;
  std::array<std::uint64_t, 2> slot_session{0, 0};
  int published_slot = 1;
  std::uint64_t ready_session = 0;
  RsiMotionCounters counters;
  bool moving = false;
  std::string session_note;
  std::uint64_t refused_session = 0;  // started away from robot.rsi_start
  std::string refused_message;
  std::uint64_t moved_session = 0;    // the session of the last move started
  bool end_reported = true;           // a failed move already reported that session's end
  std::atomic<std::uint64_t> stop_generation{0};
  std::atomic<std::int64_t> last_stop_ns{0};

  void session_loop() {
    while (!quit.load()) {
      const std::uint64_t started = handler.start_session();
      if (started != 0 && started != ready_session_now()) prepare(started);
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  }

  std::uint64_t ready_session_now() const {
    std::lock_guard lock(mutex);
    return ready_session;
  }

  void prepare(std::uint64_t session) {
    rsi::Six start = handler.start_pose();
    const bool joined = handler.joined(session);
    const std::int64_t first_delay = handler.start_delay();
    if (handler.start_session() != session) return;  // another session began meanwhile: next round
    const Eigen::Isometry3d T_base_start = to_isometry(frame_of(start));
    const Eigen::Isometry3d T_base_rsi_start = to_isometry(settings.robot.rsi_start);
    if (joined) {
      const std::string note = fmt::format(
          "RSI session {} was running before we heard it (Delay {} in its first telegram, RIst {}): holding its "
          "correction and ending it (Stop); waiting for the next session, which starts at robot.rsi_start",
          session, first_delay, pose_text(T_base_start));
      spdlog::warn("rsi motion: {}", note);
      std::lock_guard lock(mutex);
      ready_session = session;
      session_note = note;
      ++counters.sessions_joined;
      return;
    }
    const double off_mm = translation_distance_mm(T_base_start, T_base_rsi_start);
    const double off_deg = rotation_distance_deg(T_base_start, T_base_rsi_start);
    if (off_mm > settings.session_start_tolerance_mm || off_deg > settings.session_start_tolerance_deg) {
      const std::string message = fmt::format(
          "RSI session {} started at {}, not at robot.rsi_start {} ({:.2f} mm, {:.2f} deg off, tolerance {:g} mm, "
          "{:g} deg): the robot's KRL program must move to the RSI start pose before RSI_ON (pelletctl rsi-config)",
          session, pose_text(T_base_start), pose_text(T_base_rsi_start), off_mm, off_deg,
          settings.session_start_tolerance_mm, settings.session_start_tolerance_deg);
      spdlog::error("rsi motion: {}", message);
      std::lock_guard lock(mutex);
      ready_session = session;
      refused_session = session;
      refused_message = message;
      session_note = message;
      ++counters.sessions_refused;
      return;
    }
    try {
      std::lock_guard lock(mutex);
      const int slot = 1 - published_slot;
      auto streamer = std::make_unique<CorrectionStreamer>(limits, T_base_start, limits.cycle_s,
                                                           settings.robot.absolute_corrections);
      slots[static_cast<std::size_t>(slot)] = std::move(streamer);
      slot_session[static_cast<std::size_t>(slot)] = session;
      handler.publish(session, slot, slots[static_cast<std::size_t>(slot)].get());
      published_slot = slot;
      ready_session = session;
      ++counters.streamers_built;
    } catch (const std::exception& e) {
      spdlog::error("rsi motion: no streamer for session {} (start pose {}): {}", session, pose_text(T_base_start), e.what());
      std::lock_guard lock(mutex);
      ready_session = session;  // do not retry every millisecond; moves report "no session ready"
    }
  }

  // The streamer of the current session, or nullptr. Caller holds `mutex`.
  CorrectionStreamer* current_locked(std::uint64_t session) const {
    const auto slot = static_cast<std::size_t>(published_slot);
    if (ready_session != session || slot_session[slot] != session) return nullptr;
    return slots[slot].get();
  }

  void check_link(std::uint64_t session) const {
    const rsi::RsiState state = driver.state();
    if (state == rsi::RsiState::faulted) throw DeviceError("RSI fault: " + driver.status().fault_message);
    if (state == rsi::RsiState::link_lost) {
      throw DeviceError(fmt::format("RSI link lost: no telegram for {} cycles ({} ms)", settings.driver.link_lost_cycles,
                                    settings.driver.link_lost_cycles * settings.driver.cycle_ms));
    }
    if (session != 0 && driver.session() != session) {
      throw DeviceError("the RSI session restarted during the move (the robot controller ended it)");
    }
  }

  void note_waiting(const std::string& note) {
    spdlog::warn("rsi motion: {}", note);
    std::lock_guard lock(mutex);
    session_note = note;
  }

  // Waits for a streamer of the live session that is at rest and whose replies are in time;
  // returns its session. Only sessions we moved in matter: one that ends (RSITimeout, link
  // lost, or we ended it) before any motion in it is waited out for the next.
  std::uint64_t wait_ready() {
    if (!active.load()) throw DeviceError("robot: the devices are not active");
    auto deadline = after_s(settings.robot_wait_s);
    std::uint64_t waited_out = 0, joined_seen = 0;
    while (true) {
      const rsi::RsiState state = driver.state();
      const std::uint64_t session = driver.session();
      bool moved_in_it = false;
      {
        std::lock_guard lock(mutex);
        moved_in_it = session != 0 && session == moved_session;
      }
      if ((state == rsi::RsiState::faulted || state == rsi::RsiState::link_lost) && !moved_in_it && session != 0 &&
          session != waited_out) {
        waited_out = session;
        note_waiting(fmt::format("waiting for the next RSI session: session {} ended before any motion in it ({})",
                                 session, state == rsi::RsiState::faulted ? driver.status().fault_message : "link lost"));
        std::lock_guard lock(mutex);
        ++counters.sessions_waited_out;
        deadline = after_s(settings.next_session_wait_s);
      }
      if (state == rsi::RsiState::faulted) {
        // A fault is reported once, by the move that saw it; the next move starts over.
        spdlog::warn("rsi motion: acknowledging the RSI fault before the next move: {}", driver.status().fault_message);
        driver.acknowledge_fault();
      }
      if (state == rsi::RsiState::active && session != 0) {
        std::lock_guard lock(mutex);
        if (session == refused_session) throw DeviceError(refused_message);
        if (handler.joined(session) && joined_seen != session) {
          joined_seen = session;
          deadline = after_s(settings.next_session_wait_s);
        }
        CorrectionStreamer* streamer = current_locked(session);
        if (streamer && streamer->done() &&
            handler.in_time_run(session) >= static_cast<std::uint64_t>(std::max(settings.in_time_cycles, 1))) {
          if (moved_session != 0 && moved_session != session && !end_reported) {
            // The robot went back to robot.rsi_start on its own (the KRL loop) since our last
            // move: whatever step the caller was in no longer starts where it thinks.
            end_reported = true;
            throw DeviceError(fmt::format(
                "the RSI session restarted between moves (session {}, in which the robot moved, ended; session {} "
                "started at robot.rsi_start)", moved_session, session));
          }
          session_note.clear();
          return session;
        }
      }
      if (Clock::now() > deadline) {
        const rsi::RsiStatus status = driver.status();
        std::string note;
        {
          std::lock_guard lock(mutex);
          note = session_note;
        }
        throw DeviceError(fmt::format("robot not ready within {:g} s: RSI {}{}{}{}{}", settings.robot_wait_s,
                                      rsi::to_string(status.state), status.fault_message.empty() ? "" : ": ",
                                      status.fault_message, note.empty() ? "" : "; ", note));
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  }

  void wait_rest_after_stop(std::uint64_t session) {
    const auto deadline = after_s(settings.stop_wait_s);
    while (Clock::now() < deadline) {
      {
        std::lock_guard lock(mutex);
        CorrectionStreamer* streamer = current_locked(session);
        if (!streamer || streamer->done()) return;
      }
      if (driver.state() != rsi::RsiState::active) return;
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  }

  void execute(const CartesianTrajectory& trajectory, std::uint64_t session, std::uint64_t generation) {
    const Eigen::Isometry3d T_base_goal = trajectory.goal_pose();
    const auto deadline = after_s(trajectory.duration_s() * 1.2 + settings.timeout_margin_s);
    while (true) {
      if (stop_generation.load() != generation) {
        {  // again: a stop that came between planning and start() found nothing to stop
          std::lock_guard lock(mutex);
          if (CorrectionStreamer* streamer = current_locked(session)) streamer->request_stop();
        }
        wait_rest_after_stop(session);
        throw MotionInterrupted("the move was stopped (stop_motion) before it reached " + pose_text(T_base_goal));
      }
      check_link(session);
      bool done = false;
      {
        std::lock_guard lock(mutex);
        CorrectionStreamer* streamer = current_locked(session);
        if (!streamer) throw DeviceError("the RSI session restarted during the move (the robot controller ended it)");
        done = streamer->done();
      }
      StampedPose actual;
      if (done && driver.pose_history().latest(actual) &&
          translation_distance_mm(actual.T, T_base_goal) <= settings.goal_tolerance_mm &&
          rotation_distance_deg(actual.T, T_base_goal) <= settings.goal_tolerance_deg) {
        return;
      }
      if (Clock::now() > deadline) {
        const double error_mm = driver.pose_history().latest(actual) ? translation_distance_mm(actual.T, T_base_goal) : NAN;
        throw DeviceError(fmt::format("the robot did not reach {} within {:.2f} s (streamer {}, RIst {:.3f} mm away)",
                                      pose_text(T_base_goal), trajectory.duration_s() * 1.2 + settings.timeout_margin_s,
                                      done ? "done" : "still moving", error_mm));
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  }

  // The streamer's stop request is a flag taken at its next cycle, and it drops a pending
  // trajectory too: a move right after stop_motion() waits until that cycle has surely passed.
  void let_stop_settle() const {
    const std::int64_t settle_ns = 3LL * settings.driver.cycle_ms * 1'000'000;
    const std::int64_t now_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch()).count();
    const std::int64_t since = now_ns - last_stop_ns.load();
    if (since < settle_ns) std::this_thread::sleep_for(std::chrono::nanoseconds(settle_ns - since));
  }

  // Plans (under the lock, from the rest pose of the live session), starts and follows one move.
  template <typename Plan>
  void move(Plan&& plan) {
    let_stop_settle();
    const std::uint64_t session = wait_ready();
    const std::uint64_t generation = stop_generation.load();
    CartesianTrajectory trajectory;
    {
      std::lock_guard lock(mutex);
      CorrectionStreamer* streamer = current_locked(session);
      if (!streamer) throw DeviceError("the RSI session restarted before the move began");
      if (moving) throw Error("rsi motion: another move is in progress (one caller moves the robot)");
      try {
        trajectory = plan(streamer->rest_pose());
        validate_target(trajectory.goal_pose(), streamer->rsi_start_pose(), limits);
        streamer->start(trajectory);
      } catch (const LimitError&) {
        ++counters.moves_refused;
        throw;
      }
      moving = true;
      moved_session = session;
      end_reported = false;
    }
    struct NotMoving {
      Impl& impl;
      ~NotMoving() {
        std::lock_guard lock(impl.mutex);
        impl.moving = false;
      }
    } not_moving{*this};
    try {
      execute(trajectory, session, generation);
    } catch (const MotionInterrupted&) {
      std::lock_guard lock(mutex);
      ++counters.moves_interrupted;
      throw;
    } catch (const DeviceError&) {
      // Should the link come back, the robot must not resume a move nobody waits for.
      std::lock_guard lock(mutex);
      if (CorrectionStreamer* streamer = current_locked(session)) streamer->request_stop();
      ++counters.moves_failed;
      end_reported = true;  // this failure is the report of the session's end or loss
      throw;
    }
    std::lock_guard lock(mutex);
    ++counters.moves;
  }
};

RsiMotion::RsiMotion() : impl_(std::make_unique<Impl>()) {}
RsiMotion::~RsiMotion() { deactivate(); }

void RsiMotion::configure(const RsiMotionSettings& settings) {
  if (impl_->active.load()) throw Error("rsi motion: configure() while active");
  impl_->limits = CartesianLimits::from(settings.robot);
  impl_->limits.cycle_s = settings.driver.cycle_ms / 1000.0;
  impl_->settings = settings;
  // #ABSOLUTE: the driver resends the last correction while the robot reports it missed a reply.
  impl_->settings.driver.hold_while_late = settings.robot.absolute_corrections;
  if (impl_->configured) impl_->driver.cleanup();
  impl_->driver.configure(impl_->settings.driver);
  impl_->handler.set_probe(settings.cycle_probe);
  impl_->handler.set_rsi_start(to_isometry(settings.robot.rsi_start), settings.robot.absolute_corrections);
  impl_->configured = true;
}

void RsiMotion::activate() {
  if (!impl_->configured) throw Error("rsi motion: activate() before configure()");
  if (impl_->active.load()) return;
  impl_->handler.reset();
  impl_->handler.set_end_session(false);
  {
    std::lock_guard lock(impl_->mutex);
    impl_->ready_session = 0;
    impl_->slot_session = {0, 0};
    impl_->refused_session = 0;
    impl_->moved_session = 0;
    impl_->end_reported = true;
    impl_->session_note.clear();
  }
  impl_->quit = false;
  impl_->session_thread = std::thread([this] { impl_->session_loop(); });
  impl_->driver.activate(&impl_->handler);
  impl_->active = true;
}

void RsiMotion::deactivate() {
  if (!impl_->active.exchange(false)) return;
  // Stop = 1 for a few cycles ends the session on the controller (the KRL loop restarts it).
  if (impl_->driver.state() == rsi::RsiState::active) {
    impl_->handler.set_end_session(true);
    const std::uint64_t replies = impl_->driver.status().counters.replies;
    const auto deadline = after_s(0.1);
    while (impl_->driver.status().counters.replies < replies + 5 && impl_->driver.state() == rsi::RsiState::active &&
           Clock::now() < deadline) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  }
  impl_->driver.deactivate();
  impl_->quit = true;
  if (impl_->session_thread.joinable()) impl_->session_thread.join();
  impl_->handler.reset();
}

bool RsiMotion::active() const { return impl_->active.load(); }
std::uint16_t RsiMotion::bound_port() const { return impl_->driver.bound_port(); }

void RsiMotion::move_linear(const Eigen::Isometry3d& T_base_flange_goal, double speed_mm_s) {
  if (!(speed_mm_s > 0) || !std::isfinite(speed_mm_s)) {
    std::lock_guard lock(impl_->mutex);
    ++impl_->counters.moves_refused;
    throw LimitError(fmt::format("move refused: speed {} mm/s must be > 0", speed_mm_s));
  }
  if (!T_base_flange_goal.matrix().allFinite()) {
    std::lock_guard lock(impl_->mutex);
    ++impl_->counters.moves_refused;
    throw LimitError("move refused: the goal pose is not finite");
  }
  CartesianLimits limits = impl_->limits;
  limits.max_speed_mm_s = std::min(limits.max_speed_mm_s, speed_mm_s);
  impl_->move([&](const Eigen::Isometry3d& T_base_rest) {
    return CartesianTrajectory::linear(T_base_rest, T_base_flange_goal, limits);
  });
}

void RsiMotion::run(const CartesianTrajectory& trajectory) {
  impl_->move([&](const Eigen::Isometry3d& T_base_rest) {
    if (translation_distance_mm(T_base_rest, trajectory.start_pose()) > 1e-3 ||
        rotation_distance_deg(T_base_rest, trajectory.start_pose()) > 1e-3) {
      throw LimitError("trajectory refused: it starts at " + pose_text(trajectory.start_pose()) +
                       ", the robot rests at " + pose_text(T_base_rest));
    }
    return trajectory;
  });
}

Eigen::Isometry3d RsiMotion::rest_pose() {
  const std::uint64_t session = impl_->wait_ready();
  std::lock_guard lock(impl_->mutex);
  CorrectionStreamer* streamer = impl_->current_locked(session);
  if (!streamer) throw DeviceError("the RSI session restarted");
  return streamer->rest_pose();
}

void RsiMotion::stop_motion() noexcept {
  impl_->last_stop_ns.store(std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch()).count());
  impl_->stop_generation.fetch_add(1);
  try {
    std::lock_guard lock(impl_->mutex);
    if (CorrectionStreamer* streamer = impl_->current_locked(impl_->ready_session)) streamer->request_stop();
  } catch (...) {  // std::mutex::lock may throw system_error; the generation bump still interrupts
  }
}

std::optional<StampedPose> RsiMotion::latest_flange_pose() const {
  StampedPose pose;
  if (!impl_->driver.pose_history().latest(pose)) return std::nullopt;
  return pose;
}

const rsi::PoseHistory& RsiMotion::pose_history() const { return impl_->driver.pose_history(); }
const CartesianLimits& RsiMotion::limits() const { return impl_->limits; }
const RsiMotionSettings& RsiMotion::settings() const { return impl_->settings; }

RsiMotionStatus RsiMotion::status() const {
  RsiMotionStatus status;
  status.driver = impl_->driver.status();
  std::lock_guard lock(impl_->mutex);
  status.ready_session = impl_->ready_session;
  status.moving = impl_->moving;
  status.counters = impl_->counters;
  status.session_note = impl_->session_note;
  return status;
}

}  // namespace pelletcell::devices
