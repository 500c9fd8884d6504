#include "sim_hal/robot/sim_robot.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <pthread.h>
#include <sys/socket.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <mutex>
#include <thread>

#include "core/common/error.h"
#include "sim_hal/robot/reply_judge.h"

namespace pelletcell::sim {
namespace {
double correction_turn_deg(const rsi::Six& from, const rsi::Six& to) {
  const Eigen::Matrix3d R_from = kuka_rotation(from[3], from[4], from[5]);
  const Eigen::Matrix3d R_to = kuka_rotation(to[3], to[4], to[5]);
  return rad_to_deg(Eigen::AngleAxisd(R_from.transpose() * R_to).angle());
}
}  // namespace
namespace {

constexpr std::int64_t kNsPerMs = 1'000'000;

timespec to_timespec(std::int64_t ns) {
  return timespec{static_cast<time_t>(ns / 1'000'000'000), static_cast<long>(ns % 1'000'000'000)};
}

std::int64_t clock_ns(clockid_t clock) {
  timespec ts{};
  clock_gettime(clock, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

std::int64_t monotonic_ns() { return clock_ns(CLOCK_MONOTONIC); }

// Reads one datagram; `arrival` is its kernel receipt on CLOCK_MONOTONIC, or -1 when unstamped.
ssize_t receive_stamped(int fd, std::vector<char>& buffer, std::int64_t& arrival) {
  iovec iov{buffer.data(), buffer.size()};
  alignas(cmsghdr) char control[CMSG_SPACE(sizeof(timespec))];
  msghdr message{};
  message.msg_iov = &iov;
  message.msg_iovlen = 1;
  message.msg_control = control;
  message.msg_controllen = sizeof(control);
  const ssize_t n = recvmsg(fd, &message, MSG_DONTWAIT);
  arrival = -1;
  if (n < 0) return n;
  for (cmsghdr* c = CMSG_FIRSTHDR(&message); c != nullptr; c = CMSG_NXTHDR(&message, c)) {
    if (c->cmsg_level != SOL_SOCKET || c->cmsg_type != SCM_TIMESTAMPNS) continue;
    timespec stamp{};
    std::memcpy(&stamp, CMSG_DATA(c), sizeof(stamp));
    const std::int64_t age = clock_ns(CLOCK_REALTIME) - (static_cast<std::int64_t>(stamp.tv_sec) * 1'000'000'000 + stamp.tv_nsec);
    if (age >= 0 && age < 1'000'000'000) arrival = monotonic_ns() - age;
  }
  return n;
}

void sleep_until(std::int64_t t_ns) {
  const timespec ts = to_timespec(t_ns);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

rsi::Six to_six(const Eigen::Isometry3d& T) {
  const KukaFrame f = to_kuka(T);
  return {f.x_mm, f.y_mm, f.z_mm, f.a_deg, f.b_deg, f.c_deg};
}

// Corrections are in the base frame: translation added, rotation applied on the left.
Eigen::Isometry3d corrected(const Eigen::Isometry3d& start, const rsi::Six& correction) {
  Eigen::Isometry3d T = start;
  T.translation() += Eigen::Vector3d(correction[0], correction[1], correction[2]);
  T.linear() = kuka_rotation(correction[3], correction[4], correction[5]) * start.linear();
  return T;
}

constexpr std::array<std::string_view, 4> kGarbage{
    "<Rob Type=\"KUKA\"><RIst X=\"540.4\" Y=",
    "\x01\x02\xff\xfe not xml at all",
    "<Rob Type=\"KUKA\"><RIst X=\"abc\" Y=\"0\" Z=\"0\" A=\"0\" B=\"0\" C=\"0\"/><IPOC>1</IPOC></Rob>",
    "<Sen Type=\"ImFree\"><IPOC>1</IPOC></Sen>"};

}  // namespace

const char* to_string(SimStopReason reason) {
  switch (reason) {
    case SimStopReason::none: return "none";
    case SimStopReason::stopped_by_caller: return "stopped by caller";
    case SimStopReason::rsi_timeout: return "Object ETHERNET1 returns error RSITimeout";
    case SimStopReason::correction_limit: return "correction step limit exceeded";
    case SimStopReason::stop_requested: return "Stop requested by the sensor";
    case SimStopReason::sentype_mismatch: return "sensor type does not match SENTYPE";
    case SimStopReason::socket_error: return "socket error";
  }
  return "?";
}

struct SimRobot::Impl {
  SimRobotConfig config;
  int fd = -1;
  sockaddr_in sensor{};
  std::uint16_t own_port = 0;
  bool kernel_timestamps = false;
  std::thread thread;
  std::atomic<bool> running{false};

  mutable std::mutex mutex;  // guards everything below (the sim is not the system under test)
  SimRobotCounters counters;
  std::vector<SimCycleRecord> record;
  Eigen::Isometry3d tcp = Eigen::Isometry3d::Identity();
  std::array<int, 7> fault_cycles{};
  int delay_us = 0;

  void open_socket() {
    if (fd >= 0) return;
    fd = socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    if (fd < 0) throw DeviceError(std::string("sim robot: socket(): ") + std::strerror(errno));
    sockaddr_in own{};
    own.sin_family = AF_INET;
    own.sin_port = 0;
    own.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (inet_pton(AF_INET, config.sensor_address.c_str(), &sensor.sin_addr) != 1) {
      throw ConfigError("sim robot: sensor address '" + config.sensor_address + "' is not IPv4");
    }
    if (sensor.sin_addr.s_addr != htonl(INADDR_LOOPBACK)) own.sin_addr.s_addr = htonl(INADDR_ANY);
    sensor.sin_family = AF_INET;
    sensor.sin_port = htons(config.sensor_port);
    if (bind(fd, reinterpret_cast<sockaddr*>(&own), sizeof(own)) != 0) {
      throw DeviceError(std::string("sim robot: bind(): ") + std::strerror(errno));
    }
    socklen_t length = sizeof(own);
    getsockname(fd, reinterpret_cast<sockaddr*>(&own), &length);
    own_port = ntohs(own.sin_port);
    const int stamp = 1;
    kernel_timestamps = setsockopt(fd, SOL_SOCKET, SO_TIMESTAMPNS, &stamp, sizeof(stamp)) == 0;
  }

  bool take_fault(SimFault fault) {
    int& n = fault_cycles[static_cast<std::size_t>(fault)];
    if (n <= 0) return false;
    --n;
    return true;
  }

  void send(std::string_view datagram) {
    sendto(fd, datagram.data(), datagram.size(), 0, reinterpret_cast<const sockaddr*>(&sensor), sizeof(sensor));
  }

  void finish(SimStopReason reason) {
    std::lock_guard lock(mutex);
    counters.stop_reason = reason;
    counters.running = false;
    running.store(false);
  }

  // Best effort: the outcome is reported in the counters, the bench prints it.
  void setup_thread() {
    bool pinned = false, realtime = false;
    if (config.cpu >= 0) {
      cpu_set_t set;
      CPU_ZERO(&set);
      CPU_SET(config.cpu, &set);
      pinned = pthread_setaffinity_np(pthread_self(), sizeof(set), &set) == 0;
    }
    if (config.realtime) {
      sched_param param{};
      param.sched_priority = config.realtime_priority;
      int policy = 0;
      realtime = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param) == 0 &&
                 pthread_getschedparam(pthread_self(), &policy, &param) == 0 && policy == SCHED_FIFO;
    }
    std::lock_guard lock(mutex);
    counters.pinned = pinned;
    counters.realtime_scheduling = realtime;
    counters.kernel_timestamps = kernel_timestamps;
  }

  // The KRL program's way back to the start pose before RSI_ON (rsi::RsiReturnPath, the same
  // rules as krl_program()), one pose per interpolation cycle, nothing sent. The TCP moves, so a
  // part on the cup moves with it in the world. False when stop() came first.
  bool return_to_start(std::int64_t& deadline, std::uint64_t& ipoc) {
    const rsi::RsiReturnPath& r = *config.return_path;
    const Eigen::Isometry3d T_flange_cup = to_isometry(r.T_flange_tcp);
    Eigen::Isometry3d T_base_cup;
    {
      std::lock_guard lock(mutex);
      T_base_cup = tcp * T_flange_cup;
    }
    struct Leg {
      Eigen::Isometry3d T_base_cup;
      double mm_s;
    };
    std::vector<Leg> legs;
    Eigen::Isometry3d last = T_base_cup;
    if (last.translation().z() < r.safe_z_mm) {
      const Eigen::Isometry3d up = last * Eigen::Translation3d(0, 0, -r.retract_mm);
      if (up.translation().z() > last.translation().z()) legs.push_back({last = up, r.slow_mm_s});
      if (last.translation().z() < r.safe_z_mm) {
        last.translation().z() = r.safe_z_mm;
        legs.push_back({last, r.slow_mm_s});
      }
    }
    legs.push_back({to_isometry(r.rsi_start) * T_flange_cup, r.fast_mm_s});
    const double dt = static_cast<double>(config.cycle_ms) / 1000.0;
    const std::int64_t cycle_ns = config.cycle_ms * kNsPerMs;
    std::uint64_t ticks = 0;
    Eigen::Isometry3d from = T_base_cup;
    for (const Leg& leg : legs) {
      const double mm = (leg.T_base_cup.translation() - from.translation()).norm();
      const Eigen::Quaterniond q_from(from.linear()), q_to(leg.T_base_cup.linear());
      const double deg = rad_to_deg(q_from.angularDistance(q_to));
      const auto steps = static_cast<int>(std::ceil(std::max(mm / leg.mm_s, deg / r.turn_deg_s) / dt - 1e-9));
      for (int k = 1; k <= steps; ++k) {
        sleep_until(deadline);
        deadline += cycle_ns;
        ipoc += static_cast<std::uint64_t>(config.cycle_ms);
        if (!running.load()) return false;
        const double s = static_cast<double>(k) / steps;
        Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
        T.translation() = from.translation() + s * (leg.T_base_cup.translation() - from.translation());
        T.linear() = q_from.slerp(s, q_to).normalized().toRotationMatrix();
        std::lock_guard lock(mutex);
        tcp = T * T_flange_cup.inverse();
        counters.return_cycles = ++ticks;
      }
      from = leg.T_base_cup;
    }
    std::lock_guard lock(mutex);
    tcp = to_isometry(r.rsi_start);  // exactly, not up to the rounding of the last step
    return true;
  }

  void loop(std::uint64_t first_ipoc) {
    setup_thread();
    const std::int64_t cycle_ns = config.cycle_ms * kNsPerMs;
    std::int64_t deadline = monotonic_ns();
    std::uint64_t ipoc = first_ipoc;
    if (config.return_path && !return_to_start(deadline, ipoc)) return;
    Eigen::Isometry3d start;
    {
      std::lock_guard lock(mutex);
      start = to_isometry(config.start_pose);
    }
    const double dt = static_cast<double>(config.cycle_ms) / 1000.0;
    rsi::Six correction{};
    Eigen::Isometry3d actual = start;
    std::int64_t delay = 0;
    std::uint64_t total_late = 0;
    std::vector<char> out(8192), previous(8192), in(rsi::kMaxTelegramBytes);
    std::size_t previous_size = 0;
    rsi::SenTelegram reply;
    rsi::RobTelegram rob;
    std::array<std::uint64_t, 16> answered{};  // recent IPOCs that got a reply, to spot repeats
    std::size_t answered_next = 0;
    ReplyJudge judge({cycle_ns, std::int64_t{config.on_time_tolerance_us} * 1000});

    const std::int64_t spin_ns = std::int64_t{config.spin_us} * 1000;
    for (std::uint64_t tick = 0; running.load(); ++tick) {
      sleep_until(deadline - spin_ns);
      while (monotonic_ns() < deadline) {
      }
      bool drop_telegram, drop_reply, delay_telegram, duplicate, reorder, garbage, silence;
      int delay_now_us;
      {
        std::lock_guard lock(mutex);
        drop_telegram = take_fault(SimFault::drop_telegram);
        drop_reply = take_fault(SimFault::drop_reply);
        delay_telegram = take_fault(SimFault::delay_telegram);
        duplicate = take_fault(SimFault::duplicate);
        reorder = take_fault(SimFault::reorder);
        garbage = take_fault(SimFault::garbage);
        silence = take_fault(SimFault::silence);
        delay_now_us = delay_us;
      }
      const std::int64_t next_deadline = deadline + cycle_ns;
      if (silence) {
        // The interpolation clock runs on and nothing is sent, so no reply can come: the cycle is
        // late like any unanswered one, and a silence of Timeout cycles ends the session with
        // RSITimeout (it used to go on unjudged; after a silence past Timeout the sensor side
        // rightly took the next telegram for a new session and answered zero, a step back to
        // the start pose that tripped the correction step limit).
        ++delay;
        ++total_late;
        if (!config.holdon && config.absolute) correction = rsi::Six{};
        {
          std::lock_guard lock(mutex);
          counters.delay = delay;
          counters.max_delay = std::max(counters.max_delay, delay);
        }
        const std::uint64_t counted = config.timeout_counts_consecutive ? static_cast<std::uint64_t>(delay) : total_late;
        if (counted >= static_cast<std::uint64_t>(config.timeout_cycles)) {
          finish(SimStopReason::rsi_timeout);
          return;
        }
        ipoc += static_cast<std::uint64_t>(config.cycle_ms);
        deadline = next_deadline;
        continue;
      }

      const bool empty = config.empty_first_telegram && tick == 0;
      std::size_t size = 0;
      if (empty) {
        constexpr std::string_view kEmpty = "<Rob Type=\"KUKA\"></Rob>";
        std::copy(kEmpty.begin(), kEmpty.end(), out.begin());
        size = kEmpty.size();
      } else {
        rob = rsi::RobTelegram{};
        rob.has_actual_pose = rob.has_setpoint_pose = rob.has_actual_axes = rob.has_delay = rob.has_ipoc = true;
        rob.actual_pose = to_six(actual);
        rob.setpoint_pose = to_six(corrected(start, correction));
        rob.actual_axes = {0, -90, 90, 0, 0, 0};
        rob.delay = delay;
        rob.ipoc = ipoc;
        size = rsi::write_rob(out, rob, config.names, rsi::RobFormat{});
      }
      // Taken before an injected delay: that one stands for the network, not for our clock, and
      // the reply deadline runs from here.
      if (!empty) judge.telegram(ipoc, deadline, monotonic_ns());
      if (delay_telegram) sleep_until(monotonic_ns() + std::int64_t{delay_now_us} * 1000);
      if (garbage) {
        const auto& junk = kGarbage[tick % kGarbage.size()];
        send(junk);
      }
      if (!drop_telegram) {
        send({out.data(), size});
        if (duplicate) send({out.data(), size});
        if (reorder && previous_size > 0) send({previous.data(), previous_size});
      }
      std::swap(out, previous);
      previous_size = size;

      // Collect replies until the next tick, or while unanswered until the deadline (a cycle from
      // the send, ReplyJudge); only the first with this cycle's IPOC counts.
      std::uint64_t stale = 0, bad = 0, repeated = 0;
      SimStopReason stop_reason = SimStopReason::none;
      // A reply counts by the kernel's receipt stamp, even when this thread reads it later
      // (without stamps: by when it was read).
      const auto drain_replies = [&] {
        while (true) {
          std::int64_t arrival = -1;
          const ssize_t n = receive_stamped(fd, in, arrival);
          if (n < 0) break;
          if (arrival < 0) arrival = monotonic_ns();
          if (drop_reply || empty) continue;
          const auto result = rsi::parse_sen({in.data(), static_cast<std::size_t>(n)}, config.names, reply);
          if (!result.ok()) {
            ++bad;
            continue;
          }
          if (std::find(answered.begin(), answered.end(), reply.ipoc) != answered.end()) {
            ++repeated;
          } else {
            answered[answered_next++ % answered.size()] = reply.ipoc;
          }
          if (empty || !judge.answers(reply.ipoc, arrival)) {
            ++stale;
            continue;
          }
          if (reply.type_view() != config.sentype) {
            stop_reason = SimStopReason::sentype_mismatch;
            continue;
          }
          judge.accept(arrival);
          rsi::Six next = correction;
          for (std::size_t k = 0; k < 6; ++k) {
            const double value = reply.has_cart_correction ? reply.cart_correction[k] : 0.0;
            next[k] = config.absolute ? value : correction[k] + value;
          }
          bool clamped = false;
          for (std::size_t k = 0; k < 6; ++k) {
            const double limit = k < 3 ? config.max_correction_mm : config.max_correction_deg;
            const double c = std::clamp(next[k], -limit, limit);
            clamped = clamped || c != next[k];
            next[k] = c;
          }
          double step_mm = 0;
          for (std::size_t k = 0; k < 3; ++k) step_mm = std::max(step_mm, std::fabs(next[k] - correction[k]));
          // A step of the rotation is judged as the turn it makes, not per A/B/C: near B = +-90
          // (the ABC singularity) A and C swing while the tool turns smoothly, as on the real arm.
          const double turn_deg = correction_turn_deg(correction, next);
          if (step_mm > config.max_step_mm || turn_deg > config.max_step_deg) {
            stop_reason = SimStopReason::correction_limit;
            std::lock_guard lock(mutex);
            counters.trip_step_mm = step_mm;
            counters.trip_turn_deg = turn_deg;
            counters.trip_from = correction;
            counters.trip_to = next;
          }
          if (stop_reason == SimStopReason::none) correction = next;
          if (reply.has_stop && reply.stop && stop_reason == SimStopReason::none) {
            stop_reason = SimStopReason::stop_requested;
          }
          if (clamped) {
            std::lock_guard lock(mutex);
            ++counters.clamped_cycles;
          }
        }
      };
      while (true) {
        const std::int64_t window_end = empty ? next_deadline : judge.window_end_ns();
        const std::int64_t remaining = window_end - monotonic_ns();
        if (remaining <= 0) break;
        pollfd pfd{fd, POLLIN, 0};
        const timespec timeout = to_timespec(remaining);
        if (ppoll(&pfd, 1, &timeout, nullptr) > 0) drain_replies();
      }
      drain_replies();

      CycleVerdict verdict;
      if (!empty) verdict = judge.close();
      const bool in_time = verdict.in_time;
      if (!empty) {
        if (in_time) {
          delay = 0;
        } else {
          ++delay;
          ++total_late;
          if (!config.holdon && config.absolute) correction = rsi::Six{};  // the known crash cause
          const std::uint64_t counted = config.timeout_counts_consecutive ? static_cast<std::uint64_t>(delay) : total_late;
          if (counted >= static_cast<std::uint64_t>(config.timeout_cycles)) stop_reason = SimStopReason::rsi_timeout;
        }
      }

      // The TCP follows the corrected setpoint with bounded speed.
      const Eigen::Isometry3d setpoint = corrected(start, correction);
      const Eigen::Vector3d dp = setpoint.translation() - actual.translation();
      const double max_dp = config.tcp_max_speed_mm_s * dt;
      actual.translation() += dp.norm() > max_dp ? (dp * (max_dp / dp.norm())).eval() : dp;
      const Eigen::Quaterniond q_actual(actual.linear()), q_set(setpoint.linear());
      const double angle = rad_to_deg(q_actual.angularDistance(q_set));
      const double max_angle = config.tcp_max_speed_deg_s * dt;
      const double s = angle > max_angle ? max_angle / angle : 1.0;
      actual.linear() = q_actual.slerp(s, q_set).normalized().toRotationMatrix();

      {
        std::lock_guard lock(mutex);
        if (!empty) {
          ++counters.cycles;
          if (in_time) {
            ++counters.good_replies;
          } else {
            ++counters.late_cycles;
            ++(verdict.controller_late ? counters.late_robot_late : counters.late_robot_on_time);
          }
          if (!verdict.in_time_by_next_tick) ++counters.late_by_next_tick;
          if (verdict.controller_late) ++counters.telegrams_sent_late;
          if (verdict.own_lateness_ns > cycle_ns) ++counters.tick_overruns;
          counters.controller_late_ticks += verdict.missed_ticks;
          counters.max_send_lateness_us =
              std::max(counters.max_send_lateness_us, static_cast<double>(verdict.send_lateness_ns) / 1e3);
          counters.max_own_lateness_us =
              std::max(counters.max_own_lateness_us, static_cast<double>(verdict.own_lateness_ns) / 1e3);
        }
        ++counters.telegrams_sent;
        counters.stale_replies += stale;
        counters.bad_replies += bad;
        counters.repeated_replies += repeated;
        counters.delay = delay;
        counters.max_delay = std::max(counters.max_delay, delay);
        tcp = actual;
        if (!empty && record.size() < record.capacity()) {
          record.push_back({ipoc, in_time, delay, correction, to_six(setpoint), to_six(actual), verdict.send_lateness_ns,
                            verdict.reply_ns, verdict.own_lateness_ns, verdict.in_time_by_next_tick, verdict.missed_ticks});
        }
      }
      if (stop_reason != SimStopReason::none) {
        finish(stop_reason);
        return;
      }
      if (!empty) ipoc += static_cast<std::uint64_t>(config.cycle_ms);
      deadline = next_deadline;
    }
  }
};

SimRobot::SimRobot(SimRobotConfig config) : impl_(std::make_unique<Impl>()) {
  if (config.cycle_ms <= 0 || config.timeout_cycles <= 0) throw ConfigError("sim robot: cycle and timeout must be > 0");
  if (config.spin_us < 0 || config.spin_us * 2 >= config.cycle_ms * 1000) {
    throw ConfigError("sim robot: spin_us must be >= 0 and below half the cycle");
  }
  if (config.return_path) {
    rsi::validate(*config.return_path);
    config.start_pose = config.return_path->rsi_start;
  }
  impl_->config = std::move(config);
  impl_->tcp = to_isometry(impl_->config.start_pose);
  impl_->open_socket();
}

SimRobot::~SimRobot() {
  stop();
  if (impl_->fd >= 0) ::close(impl_->fd);
}

void SimRobot::start(std::uint64_t first_ipoc) {
  stop();
  {
    std::lock_guard lock(impl_->mutex);
    const auto sessions = impl_->counters.sessions;
    impl_->counters = SimRobotCounters{};
    impl_->counters.sessions = sessions + 1;
    impl_->counters.running = true;
    impl_->fault_cycles = {};  // injections belong to the session they were made in
    impl_->record.clear();
    impl_->record.reserve(impl_->config.record_capacity);
    // With the way back, the robot stands where the last session left it until it has taken it.
    if (!impl_->config.return_path) impl_->tcp = to_isometry(impl_->config.start_pose);
  }
  char drain[2048];
  while (recv(impl_->fd, drain, sizeof(drain), MSG_DONTWAIT) >= 0) {
  }
  impl_->running.store(true);
  const std::uint64_t ipoc = first_ipoc != 0 ? first_ipoc : impl_->config.first_ipoc;
  impl_->thread = std::thread([this, ipoc] { impl_->loop(ipoc); });
}

void SimRobot::stop() {
  const bool was_running = impl_->running.exchange(false);
  if (impl_->thread.joinable()) impl_->thread.join();
  std::lock_guard lock(impl_->mutex);
  if (was_running && impl_->counters.stop_reason == SimStopReason::none) {
    impl_->counters.stop_reason = SimStopReason::stopped_by_caller;
  }
  impl_->counters.running = false;
}

bool SimRobot::running() const { return impl_->running.load(); }

void SimRobot::set_start_pose(const KukaFrame& pose) {
  std::lock_guard lock(impl_->mutex);
  impl_->config.start_pose = pose;
  if (impl_->config.return_path) impl_->config.return_path->rsi_start = pose;  // the program's start pose
}

KukaFrame SimRobot::tcp_pose() const {
  std::lock_guard lock(impl_->mutex);
  return to_kuka(impl_->tcp);
}

SimRobotCounters SimRobot::counters() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->counters;
}

std::vector<SimCycleRecord> SimRobot::record() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->record;
}

std::uint16_t SimRobot::robot_port() const { return impl_->own_port; }

void SimRobot::inject(SimFault fault, int cycles, int delay_us) {
  std::lock_guard lock(impl_->mutex);
  impl_->fault_cycles[static_cast<std::size_t>(fault)] += cycles;
  if (fault == SimFault::delay_telegram) impl_->delay_us = delay_us;
}

}  // namespace pelletcell::sim
