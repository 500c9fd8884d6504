// Lifecycle and observation of the RSI driver, called from any thread; the real-time cycle is in
// rsi_thread.cpp, the logging thread in rsi_monitor.cpp.
#include "hal/kuka_rsi/rsi_driver.h"

#include <arpa/inet.h>
#include <sched.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>

#include "core/common/error.h"
#include "hal/kuka_rsi/rsi_driver_impl.h"

namespace pelletcell::rsi {

const char* to_string(RsiState state) {
  switch (state) {
    case RsiState::unconfigured: return "unconfigured";
    case RsiState::inactive: return "inactive";
    case RsiState::waiting_for_robot: return "waiting for robot";
    case RsiState::active: return "active";
    case RsiState::link_lost: return "link lost";
    case RsiState::faulted: return "faulted";
  }
  return "?";
}

const char* to_string(RsiFault fault) {
  switch (fault) {
    case RsiFault::none: return "none";
    case RsiFault::rsi_timeout: return "RSITimeout";
    case RsiFault::handler: return "motion fault";
    case RsiFault::socket: return "socket error";
  }
  return "?";
}

RsiDriverSettings settings_from(const RobotSpec& robot) {
  RsiDriverSettings s;
  s.listen_address = robot.rsi_listen_address;
  s.port = robot.rsi_port;
  s.cycle_ms = robot.cycle_ms;
  s.link_lost_cycles = robot.link_lost_cycles;
  s.rsi_timeout_cycles = robot.rsi_timeout_cycles;
  s.format.sentype = robot.sentype;
  s.hold_while_late = robot.absolute_corrections;
  s.standby_reply = robot.rsi_standby_reply;
  s.cpu = robot.rsi_cpu;
  s.standby_cpu = robot.rsi_standby_cpu;
  s.spin_us = robot.rsi_spin_us;
  s.standby_after_us = robot.rsi_standby_after_us;
  s.names = telegram_names_from(robot.telegram);
  return s;
}

RsiTelegramNames telegram_names_from(const RsiTelegramSpec& spec) {
  RsiTelegramNames names;
  names.rob_root = spec.rob_root;
  names.sen_root = spec.sen_root;
  names.actual_pose = spec.actual_pose;
  names.setpoint_pose = spec.setpoint_pose;
  names.actual_axes = spec.actual_axes;
  names.setpoint_axes = spec.setpoint_axes;
  names.external_axes = spec.external_axes;
  names.delay = spec.delay;
  names.ipoc = spec.ipoc;
  names.cart_correction = spec.cart_correction;
  names.axis_correction = spec.axis_correction;
  names.stop = spec.stop;
  names.message = spec.message;
  names.digital_inputs = spec.digital_inputs;
  return names;
}

void RsiDriver::Impl::close_socket() {
  if (fd >= 0) ::close(fd);
  fd = -1;
}

RsiDriver::RsiDriver() : impl_(std::make_unique<Impl>()) {}

RsiDriver::~RsiDriver() {
  deactivate();
  impl_->close_socket();
}

void RsiDriver::configure(const RsiDriverSettings& settings) {
  if (impl_->running.load()) throw ConfigError("rsi: configure() while active; deactivate first");
  if (settings.cycle_ms != 4 && settings.cycle_ms != 12) {
    throw ConfigError("rsi: cycle_ms must be 4 (#IPO_FAST) or 12 (#IPO), got " + std::to_string(settings.cycle_ms));
  }
  if (settings.link_lost_cycles < 1 || settings.rsi_timeout_cycles < 1) {
    throw ConfigError("rsi: link_lost_cycles and rsi_timeout_cycles must be >= 1");
  }
  if (settings.names.digital_inputs.size() > kMaxDigitalInputs) {
    throw ConfigError("rsi: at most " + std::to_string(kMaxDigitalInputs) + " digital inputs");
  }
  if (settings.format.sentype.empty()) throw ConfigError("rsi: sentype is empty");
  // CPU_SET silently ignores a CPU beyond the set; refuse it here rather than run unpinned.
  for (const int cpu : {settings.cpu, settings.standby_cpu}) {
    if (cpu < -1 || cpu >= CPU_SETSIZE) {
      throw ConfigError("rsi: a CPU to pin to must be -1 (none) or 0.." + std::to_string(CPU_SETSIZE - 1) + ", got " +
                        std::to_string(cpu));
    }
  }
  if (settings.spin_us < 0 || settings.spin_us * 2 >= settings.cycle_ms * 1000) {
    throw ConfigError("rsi: spin_us must be >= 0 and below half the cycle, got " + std::to_string(settings.spin_us));
  }
  if (settings.standby_reply) {
    if (settings.standby_after_us <= 0 || settings.standby_after_us >= settings.cycle_ms * 1000) {
      throw ConfigError("rsi: standby_after_us must be > 0 and below the cycle, got " +
                        std::to_string(settings.standby_after_us));
    }
    if (settings.standby_cpu >= 0 && settings.standby_cpu == settings.cpu) {
      throw ConfigError("rsi: the standby thread must not share the RSI thread's CPU " + std::to_string(settings.cpu) +
                        ": a stop of that CPU would stop both");
    }
  }
  impl_->close_socket();
  impl_->settings = settings;

  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(settings.port);
  if (inet_pton(AF_INET, settings.listen_address.c_str(), &address.sin_addr) != 1) {
    throw ConfigError("rsi: listen address '" + settings.listen_address + "' is not an IPv4 address");
  }
  const int fd = socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) throw DeviceError(std::string("rsi: socket(): ") + std::strerror(errno));
  const int reuse = 1;
  setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &reuse, sizeof(reuse));
  if (bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof(address)) != 0) {
    const int error = errno;
    ::close(fd);
    throw DeviceError("rsi: cannot bind " + settings.listen_address + ":" + std::to_string(settings.port) +
                      ": " + std::strerror(error));
  }
  // Receipt stamped by the kernel: the true arrival even when the RSI thread was held up.
  const int stamp = 1;
  impl_->kernel_timestamps = setsockopt(fd, SOL_SOCKET, SO_TIMESTAMPNS, &stamp, sizeof(stamp)) == 0;
  socklen_t length = sizeof(address);
  getsockname(fd, reinterpret_cast<sockaddr*>(&address), &length);
  impl_->fd = fd;
  impl_->port = ntohs(address.sin_port);
  impl_->receive_buffer = std::make_unique<char[]>(kMaxTelegramBytes);
  impl_->poses = std::make_unique<PoseHistory>(settings.pose_history_size);
  impl_->cycle_log = std::make_unique<SeqlockRing<CycleLogEntry>>(settings.cycle_log_size);
  impl_->commands = std::make_unique<SpscQueue<RsiCommand>>(settings.command_queue_size);
  impl_->state.store(RsiState::inactive);
}

void RsiDriver::activate(RsiCycleHandler* handler) {
  if (impl_->state.load() == RsiState::unconfigured) throw ConfigError("rsi: activate() before configure()");
  if (impl_->running.load()) return;
  impl_->handler = handler;
  impl_->have_last = false;
  impl_->affinity_errno.store(0);  // a refusal of an earlier activation's CPU is not this one's
  impl_->standby_affinity_errno.store(0);
  impl_->fault.store(RsiFault::none);
  impl_->state.store(RsiState::waiting_for_robot);
  impl_->running.store(true);
  impl_->thread_ready.store(false);
  impl_->rsi_thread = std::thread([this] { impl_->rsi_loop(); });
  // mlockall faults in every mapped page and can take long on a loaded machine: the robot must
  // not be answered by a thread that is still setting up, so activation waits for it.
  for (int i = 0; i < 10000 && !impl_->thread_ready.load(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  if (impl_->settings.standby_reply) {
    impl_->standby_ready.store(false);
    impl_->standby_thread = std::thread([this] { impl_->standby_loop(); });
    for (int i = 0; i < 10000 && !impl_->standby_ready.load(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  impl_->monitor_thread = std::thread([this] { impl_->monitor_loop(); });
}

void RsiDriver::deactivate() {
  if (!impl_->running.exchange(false)) return;
  if (impl_->rsi_thread.joinable()) impl_->rsi_thread.join();
  if (impl_->standby_thread.joinable()) impl_->standby_thread.join();
  impl_->standby_ready.store(false);
  impl_->pending_slot = -1;
  if (impl_->monitor_thread.joinable()) impl_->monitor_thread.join();
  if (impl_->state.load() != RsiState::faulted) impl_->state.store(RsiState::inactive);
}

void RsiDriver::cleanup() {
  deactivate();
  impl_->close_socket();
  impl_->state.store(RsiState::unconfigured);
}

void RsiDriver::acknowledge_fault() {
  if (impl_->running.load()) {
    impl_->acknowledge_requested.store(true);
  } else if (impl_->state.load() == RsiState::faulted) {
    impl_->fault.store(RsiFault::none);
    impl_->state.store(RsiState::inactive);
  }
}

std::uint16_t RsiDriver::bound_port() const { return impl_->port; }
RsiState RsiDriver::state() const { return impl_->state.load(); }
std::uint64_t RsiDriver::session() const { return impl_->current_session.load(); }
const PoseHistory& RsiDriver::pose_history() const {
  if (!impl_->poses) throw ConfigError("rsi: pose_history() before configure()");
  return *impl_->poses;
}

std::vector<CycleLogEntry> RsiDriver::recent_cycles(std::size_t max_entries) const {
  if (!impl_->cycle_log) return {};
  return impl_->recent(max_entries);
}

void RsiDriver::reset_statistics() {
  if (impl_->running.load()) {
    impl_->reset_requested.store(true);
  } else {
    impl_->reset_statistics_now();
  }
}

bool RsiDriver::push_command(const RsiCommand& command) {
  return impl_->commands && impl_->commands->push(command);
}

void RsiDriver::stall_rsi_thread_for_test(int ms) { impl_->test_stall_ms.store(ms); }

RsiDriver::TestStalls RsiDriver::test_stalls() const {
  return {impl_->test_stalls_begun.load(), impl_->test_stalls_ended.load()};
}

std::size_t RsiDriver::queued_commands() const { return impl_->commands ? impl_->commands->size() : 0; }

RsiStatus RsiDriver::status() const {
  const Impl& d = *impl_;
  RsiStatus s;
  s.state = d.state.load();
  s.fault = d.fault.load();
  s.fault_message = d.fault_message();
  RsiCounters& c = s.counters;
  c.datagrams = d.datagrams.get();
  c.replies = d.replies.get();
  c.stale_skipped = d.stale_skipped.get();
  c.duplicates = d.duplicates.get();
  c.reordered = d.reordered.get();
  c.garbage = d.garbage.get();
  c.without_ipoc = d.without_ipoc.get();
  c.ipoc_gaps = d.ipoc_gaps.get();
  c.late_replies = d.late_replies.get();
  c.held_cycles = d.held_cycles.get();
  c.max_delay = d.max_delay.load();
  c.sessions = d.sessions.get();
  c.link_losses = d.link_losses.get();
  c.interval_warnings = d.interval_warnings.get();
  c.overruns = d.overruns.get();
  c.send_errors = d.send_errors.get();
  c.command_underruns = d.command_underruns.get();
  c.page_faults = d.page_faults.get();
  c.spin_hits = d.spin_hits.get();
  c.spin_misses = d.spin_misses.get();
  c.standby_replies = d.standby_replies.get();
  c.standby_refused = d.standby_refused.get();
  if (const auto n = d.interval_count.get(); n > 0) {
    c.interval_min_ms = static_cast<double>(d.interval_min_ns.load()) / 1e6;
    c.interval_max_ms = static_cast<double>(d.interval_max_ns.load()) / 1e6;
    c.interval_mean_ms = static_cast<double>(d.interval_sum_ns.load()) / 1e6 / static_cast<double>(n);
  }
  s.reply_latency = d.latency.summary();
  s.wakeup_latency = d.wakeup_latency.summary();
  s.kernel_timestamps = d.kernel_timestamps;
  s.cpu = d.settings.cpu;
  s.pinned = d.settings.cpu >= 0 && d.thread_ready.load() && d.affinity_errno.load() == 0;
  s.standby_cpu = d.settings.standby_cpu;
  s.standby_pinned = d.settings.standby_cpu >= 0 && d.standby_ready.load() && d.standby_affinity_errno.load() == 0;
  s.realtime_scheduling = d.realtime_ok.load();
  s.memory_locked = d.memory_locked.load();
  s.standby_running = d.standby_ready.load();
  s.standby_realtime = d.standby_realtime_ok.load();
  for (std::size_t k = 0; k < 6; ++k) s.last_actual_pose[k] = d.last_pose[k].load();
  s.last_ipoc = d.last_ipoc.load();
  return s;
}

}  // namespace pelletcell::rsi
