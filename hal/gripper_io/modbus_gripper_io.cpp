// The Modbus TCP gripper driver: one thread owns the libmodbus context (contexts are not
// thread-safe), polls the inputs, executes queued commands and owns the reconnect loop with
// exponential backoff (MODBUS_ERROR_RECOVERY_LINK is never enabled: it can block for seconds).
#include <modbus/modbus.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <mutex>
#include <optional>
#include <thread>

#include "core/common/error.h"
#include "hal/gripper_io/gripper_io.h"
#include "hal/gripper_io/modbus_errors.h"

namespace pelletcell::gripper {
namespace {

using Clock = std::chrono::steady_clock;

std::chrono::microseconds ms_to_us(double ms) {
  return std::chrono::microseconds(static_cast<std::int64_t>(std::llround(ms * 1000.0)));
}

struct Pending {
  GripperCommand command;
  std::promise<GripperResult> promise;
};

GripperResult failure(std::string error, const GripperStatus& status) {
  GripperResult result;
  result.error = std::move(error);
  result.status = status;
  return result;
}

class ModbusGripperIo final : public GripperIo {
 public:
  ModbusGripperIo() { publish(); }
  ~ModbusGripperIo() override { deactivate(); }

  void configure(const GripperIoSettings& settings) override {
    if (thread_.joinable()) throw Error("gripper I/O: configure() while active; deactivate first");
    check_settings(settings);
    settings_ = settings;
    device_ = "gripper I/O " + settings.map.address + ":" + std::to_string(settings.map.port) +
              " unit " + std::to_string(settings.map.unit_id);
    working_ = GripperStatus{};
    working_.tool = settings.tool;
    working_.state = GripperLinkState::inactive;
    publish();
  }

  void activate() override {
    if (working_.state == GripperLinkState::unconfigured) {
      throw Error("gripper I/O: activate() before configure()");
    }
    if (thread_.joinable()) return;
    working_.state = GripperLinkState::connecting;
    publish();
    {
      std::lock_guard lock(mutex_);
      stop_ = false;
      accepting_ = true;
    }
    thread_ = std::thread([this] { run(); });
  }

  void deactivate() override {
    if (!thread_.joinable()) return;
    {
      std::lock_guard lock(mutex_);
      stop_ = true;
      accepting_ = false;
    }
    wake_.notify_all();
    thread_.join();
    fail_pending("deactivated");
    working_.state = GripperLinkState::inactive;
    working_.connected = false;
    publish();
  }

  std::future<GripperResult> submit(GripperCommand command) override {
    Pending pending{command, {}};
    auto future = pending.promise.get_future();
    {
      std::lock_guard lock(mutex_);
      if (!accepting_) {
        pending.promise.set_value(failure(device_ + ": not active", *snapshot()));
        return future;
      }
      queue_.push_back(std::move(pending));
    }
    wake_.notify_all();
    return future;
  }

  GripperStatus status() const override { return *snapshot(); }

 private:
  // ---- driver thread -----------------------------------------------------------------------
  void run() {
    double backoff_ms = settings_.backoff_initial_ms;
    while (!stopping()) {
      if (ctx_ == nullptr) {
        // A connect that is refused, or accepted by a device that then does not answer, is a
        // failed attempt: both back off, or a silent device would be hammered with connects.
        const bool usable = connect() && (poll() || ctx_ != nullptr);
        if (!usable) {
          working_.state = GripperLinkState::reconnecting;
          publish();
          fail_pending(device_ + ": not connected: " + working_.last_error);
          wait_disconnected(Clock::now() + ms_to_us(backoff_ms));
          backoff_ms = std::min(backoff_ms * 2, settings_.backoff_max_ms);
          continue;
        }
        if (working_.inputs_valid) backoff_ms = settings_.backoff_initial_ms;
        next_poll_ = Clock::now() + ms_to_us(settings_.poll_interval_ms);
      }
      if (auto pending = take_command()) {
        pending->promise.set_value(execute_now(pending->command));
        continue;
      }
      if (Clock::now() >= next_poll_) {
        poll();
        next_poll_ = Clock::now() + ms_to_us(settings_.poll_interval_ms);
      }
      wait_connected(next_poll_);
    }
    disconnect();
  }

  bool stopping() {
    std::lock_guard lock(mutex_);
    return stop_;
  }

  std::optional<Pending> take_command() {
    std::lock_guard lock(mutex_);
    if (queue_.empty()) return std::nullopt;
    Pending pending = std::move(queue_.front());
    queue_.pop_front();
    return pending;
  }

  void wait_connected(Clock::time_point deadline) {
    std::unique_lock lock(mutex_);
    wake_.wait_until(lock, deadline, [&] { return stop_ || !queue_.empty(); });
  }

  // While the link is down, commands fail at once (with the cause) instead of waiting it out.
  void wait_disconnected(Clock::time_point deadline) {
    while (Clock::now() < deadline) {
      {
        std::unique_lock lock(mutex_);
        wake_.wait_until(lock, deadline, [&] { return stop_ || !queue_.empty(); });
        if (stop_) return;
      }
      fail_pending(device_ + ": not connected: " + working_.last_error);
    }
  }

  void fail_pending(const std::string& why) {
    std::deque<Pending> failed;
    {
      std::lock_guard lock(mutex_);
      failed.swap(queue_);
    }
    for (auto& pending : failed) pending.promise.set_value(failure(why, working_));
  }

  bool connect() {
    ++working_.connect_attempts;
    const GripperIoMap& m = settings_.map;
    ctx_ = modbus_new_tcp(m.address.c_str(), m.port);
    if (ctx_ == nullptr) {
      working_.last_error = device_ + ": cannot create a Modbus TCP context: " +
                            describe_errno(errno, m.timeout_ms);
      return false;
    }
    const auto timeout = ms_to_us(m.timeout_ms).count();
    const auto sec = static_cast<std::uint32_t>(timeout / 1000000);
    const auto usec = static_cast<std::uint32_t>(timeout % 1000000);
    // libmodbus 3.1.6 connects non-blocking and waits at most the response timeout.
    if (modbus_set_slave(ctx_, m.unit_id) == -1 ||
        modbus_set_response_timeout(ctx_, sec, usec) == -1 ||
        modbus_set_byte_timeout(ctx_, sec, usec) == -1 || modbus_connect(ctx_) == -1) {
      working_.last_error = device_ + ": connecting: " + describe_errno(errno, m.timeout_ms);
      modbus_free(ctx_);
      ctx_ = nullptr;
      return false;
    }
    ++working_.connections;
    working_.connected = true;
    working_.inputs_valid = false;
    working_.state = GripperLinkState::connected;
    publish();
    watchdog_refused_ = false;
    program_watchdog();
    return true;
  }

  // The polls are the watchdog's trigger; if they stop (controller dead, cable pulled) the
  // coupler drops its outputs instead of holding the vacuum valve in its last state.
  void program_watchdog() {
    const GripperIoMap& m = settings_.map;
    if (!watchdog_enabled(m) || ctx_ == nullptr) return;
    const auto counts = static_cast<int>(std::ceil(m.watchdog_time_ms / m.watchdog_unit_ms));
    if (modbus_write_register(ctx_, m.watchdog_register, counts) != 1) {
      const int err = errno;
      watchdog_refused_ = is_modbus_exception(err);
      io_error(err, "writing holding register " + std::to_string(m.watchdog_register) + " (watchdog time)");
    }
  }

  void disconnect() {
    if (ctx_ == nullptr) return;
    modbus_close(ctx_);
    modbus_free(ctx_);
    ctx_ = nullptr;
    working_.connected = false;
    working_.inputs_valid = false;
  }

  // A Modbus exception means the device is there but refuses our map: faulted, link kept.
  // Anything else (timeout, reset, garbage) drops the link; the run loop reconnects.
  void io_error(int err, const std::string& what) {
    working_.last_error = device_ + ": " + what + ": " + describe_errno(err, settings_.map.timeout_ms);
    if (is_modbus_exception(err)) {
      working_.state = GripperLinkState::faulted;
    } else {
      disconnect();
      working_.state = GripperLinkState::reconnecting;
    }
    publish();
  }

  bool read_input(int address, const char* name, bool& out) {
    if (address < 0) return true;
    std::uint8_t value = 0;
    if (modbus_read_input_bits(ctx_, address, 1, &value) != 1) {
      io_error(errno, "reading discrete input " + std::to_string(address) + " (" + name + ")");
      return false;
    }
    out = value != 0;
    return true;
  }

  bool read_register(int address, const char* name, double& out) {
    if (address < 0) return true;
    std::uint16_t value = 0;
    if (modbus_read_input_registers(ctx_, address, 1, &value) != 1) {
      io_error(errno, "reading input register " + std::to_string(address) + " (" + name + ")");
      return false;
    }
    out = value;
    return true;
  }

  // The tube-mouth barriers in one request over their address span (a real coupler's inputs sit
  // side by side); every poll counts the rising edges, so a pellet's pulse (stretched by the
  // barrier's off-delay beyond a poll interval and a blow pulse) is counted although the
  // controller reads the status less often. Counts carry across reconnects (a pulse during an
  // outage is missed: the controller then judges the tube jammed, the safe side).
  bool read_tube_mouths(GripperStatus& s) {
    const std::vector<int>& inputs = settings_.map.input_tube_mouth;
    if (inputs.empty()) return true;
    const auto [lo, hi] = std::minmax_element(inputs.begin(), inputs.end());
    std::vector<std::uint8_t> bits(static_cast<std::size_t>(*hi - *lo + 1), 0);
    if (modbus_read_input_bits(ctx_, *lo, static_cast<int>(bits.size()), bits.data()) != static_cast<int>(bits.size())) {
      io_error(errno, "reading discrete inputs " + std::to_string(*lo) + ".." + std::to_string(*hi) + " (tube_mouth)");
      return false;
    }
    s.mouth_interrupted.resize(inputs.size(), false);
    s.mouth_passes.resize(inputs.size(), 0);
    for (std::size_t t = 0; t < inputs.size(); ++t) {
      const bool now = bits[static_cast<std::size_t>(inputs[t] - *lo)] != 0;
      if (now && !s.mouth_interrupted[t]) ++s.mouth_passes[t];
      s.mouth_interrupted[t] = now;
    }
    return true;
  }

  bool write_coil(int address, const char* name, bool value, bool& commanded) {
    if (modbus_write_bit(ctx_, address, value ? 1 : 0) != 1) {
      io_error(errno, "writing coil " + std::to_string(address) + " (" + name + ")");
      return false;
    }
    commanded = value;
    return true;
  }

  bool poll() {
    if (ctx_ == nullptr) return false;
    const GripperIoMap& m = settings_.map;
    GripperStatus& s = working_;
    bool ok = read_input(m.input_part_present, "part_present", s.part_present);
    if (settings_.tool == GripperTool::vacuum) {
      ok = ok && read_register(m.register_vacuum_mbar, "vacuum_mbar", s.vacuum_mbar) &&
           read_input(m.input_vacuum_ok, "vacuum_ok", s.vacuum_ok);
      if (ok && m.input_vacuum_ok < 0) s.vacuum_ok = s.vacuum_mbar >= m.vacuum_ok_mbar;
    } else {
      ok = ok && read_input(m.input_open_reached, "open_reached", s.open_reached) &&
           read_input(m.input_closed_reached, "closed_reached", s.closed_reached);
    }
    ok = ok && read_tube_mouths(s);
    if (!ok) return false;
    s.inputs_valid = true;
    // A watchdog the device refused stays a fault: the outputs are not protected.
    s.state = watchdog_refused_ ? GripperLinkState::faulted : GripperLinkState::connected;
    ++s.polls;
    publish();
    return true;
  }

  GripperResult execute_now(GripperCommand command) {
    const bool vacuum = settings_.tool == GripperTool::vacuum;
    const bool needs_vacuum = command == GripperCommand::vacuum_on ||
                              command == GripperCommand::vacuum_off ||
                              command == GripperCommand::blow_off;
    const bool needs_fingers = command == GripperCommand::open || command == GripperCommand::close;
    if ((needs_vacuum && !vacuum) || (needs_fingers && vacuum)) {
      return failure(device_ + ": " + to_string(command) + " is not a command of a " +
                         to_string(settings_.tool) + " tool", working_);
    }
    if (ctx_ == nullptr) return failure(device_ + ": not connected: " + working_.last_error, working_);
    const GripperIoMap& m = settings_.map;
    GripperStatus& s = working_;
    bool ok = true;
    switch (command) {
      case GripperCommand::vacuum_on:
        ok = write_coil(m.coil_blow_off, "blow_off", false, s.blow_commanded) &&
             write_coil(m.coil_vacuum_on, "vacuum_on", true, s.vacuum_commanded);
        break;
      case GripperCommand::vacuum_off:
        ok = write_coil(m.coil_vacuum_on, "vacuum_on", false, s.vacuum_commanded);
        break;
      case GripperCommand::blow_off:
        ok = write_coil(m.coil_vacuum_on, "vacuum_on", false, s.vacuum_commanded) &&
             write_coil(m.coil_blow_off, "blow_off", true, s.blow_commanded);
        if (ok) {
          std::this_thread::sleep_for(ms_to_us(settings_.blow_pulse_ms));
          ok = write_coil(m.coil_blow_off, "blow_off", false, s.blow_commanded);
        }
        break;
      case GripperCommand::open:
        ok = write_coil(m.coil_close, "close", false, s.close_commanded) &&
             write_coil(m.coil_open, "open", true, s.open_commanded);
        break;
      case GripperCommand::close:
        ok = write_coil(m.coil_open, "open", false, s.open_commanded) &&
             write_coil(m.coil_close, "close", true, s.close_commanded);
        break;
      case GripperCommand::refresh:
        break;
    }
    ok = ok && poll();
    next_poll_ = Clock::now() + ms_to_us(settings_.poll_interval_ms);
    if (!ok) return failure(working_.last_error, working_);
    GripperResult result;
    result.ok = true;
    result.status = working_;
    return result;
  }

  // The status is published as an immutable copy; readers hold the lock only for a pointer
  // copy, never while the driver talks to the device. (GCC 12's atomic<shared_ptr> would do the
  // same with a lock bit, but ThreadSanitizer reports its internals.)
  void publish() {
    auto next = std::make_shared<const GripperStatus>(working_with_time());
    std::lock_guard lock(snapshot_mutex_);
    snapshot_.swap(next);
  }

  const GripperStatus& working_with_time() {
    working_.updated = Clock::now();
    return working_;
  }

  std::shared_ptr<const GripperStatus> snapshot() const {
    std::lock_guard lock(snapshot_mutex_);
    return snapshot_;
  }

  GripperIoSettings settings_;
  std::string device_ = "gripper I/O";
  std::thread thread_;
  std::mutex mutex_;              // guards queue_, stop_, accepting_
  std::condition_variable wake_;
  std::deque<Pending> queue_;
  bool stop_ = false;
  bool accepting_ = false;        // submit() queues (activate .. deactivate); thread_ is not shared
  mutable std::mutex snapshot_mutex_;
  std::shared_ptr<const GripperStatus> snapshot_;
  // Owned by the driver thread while it runs (by the caller otherwise).
  GripperStatus working_;
  modbus_t* ctx_ = nullptr;
  Clock::time_point next_poll_{};
  bool watchdog_refused_ = false;
};

}  // namespace

std::unique_ptr<GripperIo> make_modbus_gripper_io() { return std::make_unique<ModbusGripperIo>(); }

}  // namespace pelletcell::gripper
