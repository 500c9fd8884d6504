// The "sim" camera source: a TCP client of pelletcell-sim's camera stream. No thread: grab()
// sends GRAB and reads one frame within its deadline on the caller's thread. Any failure drops
// the link (the byte stream may have lost its framing); the next grab connects again. A link
// kept from an earlier grab that turns out dead before any reply byte (the server restarted in
// between) is replaced once within the same deadline, so a restart costs no failed grab.
#include <poll.h>
#include <sys/socket.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "core/common/error.h"
#include "hal/camera/camera_source_drivers.h"
#include "hal/camera/camera_stream.h"
#include "hal/llt_scanner/socket_util.h"

namespace pelletcell::camera {
namespace {

using scanner::monotonic_ns;
using scanner::UniqueFd;

struct GrabFailure {
  std::string why;
  bool before_reply = false;  // nothing of the reply had arrived
  bool timeout = false;
  bool bad_frame = false;
};

class SimCameraSource final : public CameraSource {
 public:
  ~SimCameraSource() override { deactivate(); }

  void configure(const CameraSourceSettings& settings) override {
    std::lock_guard grab_lock(grab_mutex_);
    if (settings.driver != "sim") throw ConfigError("camera sim source: driver is '" + settings.driver + "'");
    if (settings.address.empty()) throw ConfigError("camera sim source: camera.address is empty");
    if (settings.port == 0) throw ConfigError("camera sim source: camera.port is 0");
    if (!(settings.timeout_ms > 0)) throw ConfigError("camera sim source: timeout_ms must be > 0");
    if (active_.load()) throw ConfigError("camera sim source: configure() while active; deactivate first");
    try {
      target_ = scanner::resolve_ipv4(settings.address, settings.port);
    } catch (const DeviceError& e) {
      throw ConfigError(std::string("camera sim source: ") + e.what());
    }
    settings_ = settings;
    name_ = device_name(settings);
    std::lock_guard lock(status_mutex_);
    status_ = CameraStatus{};
    status_.state = CameraState::inactive;
  }

  void activate() override {
    std::lock_guard grab_lock(grab_mutex_);
    {
      std::lock_guard lock(status_mutex_);
      if (status_.state == CameraState::unconfigured) throw ConfigError("camera sim source: activate() before configure()");
    }
    if (active_.exchange(true)) return;
    std::string error;
    if (!connect(monotonic_ns() + ms_to_ns(settings_.timeout_ms), error)) set_disconnected(error);
  }

  void deactivate() override {
    if (!active_.exchange(false)) return;
    wake_.notify();
    std::lock_guard grab_lock(grab_mutex_);  // a grab in progress sees !active_ and ends
    wake_.drain();
    fd_.reset();
    std::lock_guard lock(status_mutex_);
    status_.state = CameraState::inactive;
  }

  CameraFrame grab(double timeout_ms) override {
    std::lock_guard grab_lock(grab_mutex_);
    if (!active_.load()) throw DeviceError(name_ + ": grab() while not active");
    if (!(timeout_ms > 0)) throw DeviceError(name_ + ": grab timeout must be > 0 ms");
    const std::int64_t deadline = monotonic_ns() + ms_to_ns(timeout_ms);
    for (int attempt = 0;; ++attempt) {
      const bool reused = fd_.valid();
      std::string error;
      if (!reused && !connect(deadline, error)) fail({error, true, monotonic_ns() >= deadline});
      GrabFailure failure;
      if (auto frame = request_frame(deadline, failure)) {
        frame->host_receive_ns = monotonic_ns();
        std::lock_guard lock(status_mutex_);
        ++status_.frames;
        return std::move(*frame);
      }
      fd_.reset();
      if (!(reused && failure.before_reply && !failure.timeout && attempt == 0 && active_.load())) fail(failure);
    }
  }

  CameraStatus status() const override {
    std::lock_guard lock(status_mutex_);
    return status_;
  }

 private:
  static std::int64_t ms_to_ns(double ms) { return static_cast<std::int64_t>(ms * 1e6); }
  static int poll_ms(std::int64_t deadline) {
    return static_cast<int>(std::clamp<std::int64_t>((deadline - monotonic_ns()) / 1'000'000 + 1, 0, 50));
  }

  bool connect(std::int64_t deadline, std::string& error) {
    const double remaining_ms = static_cast<double>(deadline - monotonic_ns()) * 1e-6;
    if (remaining_ms <= 0) {
      error = "no time left to connect";
      return false;
    }
    fd_ = scanner::connect_with_timeout(target_, remaining_ms, error, [this] { return !active_.load(); });
    if (!fd_.valid()) return false;
    std::lock_guard lock(status_mutex_);
    ++status_.connects;
    status_.state = CameraState::connected;
    return true;
  }

  // GRAB, then one frame. nullopt with the cause on any failure.
  std::optional<CameraFrame> request_frame(std::int64_t deadline, GrabFailure& failure) {
    std::string_view command = kGrabCommand;
    while (!command.empty()) {
      const ssize_t sent = ::send(fd_.get(), command.data(), command.size(), MSG_NOSIGNAL);
      if (sent > 0) {
        command.remove_prefix(static_cast<std::size_t>(sent));
        continue;
      }
      if (sent < 0 && errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) {
        failure = {"sending GRAB: " + scanner::errno_text(errno), true};
        return std::nullopt;
      }
      if (!wait_readable_or_writable(POLLOUT, deadline, failure)) return std::nullopt;
    }
    std::vector<std::uint8_t> bytes(kFrameHeaderBytes);
    if (!receive(bytes, 0, deadline, failure)) return std::nullopt;
    FrameHeader header;
    try {
      header = parse_frame_header(bytes);
    } catch (const ProtocolError& e) {
      failure = {e.what(), false, false, true};
      return std::nullopt;
    }
    bytes.resize(kFrameHeaderBytes + header.payload_bytes);
    if (!receive(bytes, kFrameHeaderBytes, deadline, failure)) return std::nullopt;
    return decode_frame(header, std::span(bytes).subspan(kFrameHeaderBytes));
  }

  bool receive(std::vector<std::uint8_t>& bytes, std::size_t filled, std::int64_t deadline, GrabFailure& failure) {
    const bool reply_started = filled > 0;
    while (filled < bytes.size()) {
      const ssize_t got = ::recv(fd_.get(), bytes.data() + filled, bytes.size() - filled, MSG_DONTWAIT);
      if (got > 0) {
        filled += static_cast<std::size_t>(got);
        continue;
      }
      const bool nothing_yet = !reply_started && filled == 0;
      if (got == 0) {
        failure = {"connection closed by the server", nothing_yet};
        return false;
      }
      if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) {
        failure = {"recv(): " + scanner::errno_text(errno), nothing_yet};
        return false;
      }
      if (!wait_readable_or_writable(POLLIN, deadline, failure)) {
        failure.before_reply = nothing_yet;
        return false;
      }
    }
    return true;
  }

  bool wait_readable_or_writable(short events, std::int64_t deadline, GrabFailure& failure) {
    while (true) {
      if (!active_.load()) {
        failure = {"deactivated during grab"};
        return false;
      }
      if (monotonic_ns() >= deadline) {
        failure = {"no frame within the timeout", false, true};
        return false;
      }
      pollfd fds[2] = {{fd_.get(), events, 0}, {wake_.fd(), POLLIN, 0}};
      const int ready = ::poll(fds, 2, poll_ms(deadline));
      if (ready < 0 && errno != EINTR) {
        failure = {"poll(): " + scanner::errno_text(errno)};
        return false;
      }
      if (ready > 0 && fds[0].revents != 0) return true;
    }
  }

  void set_disconnected(const std::string& error) {
    std::lock_guard lock(status_mutex_);
    status_.state = CameraState::disconnected;
    status_.last_error = name_ + ": " + error;
  }

  [[noreturn]] void fail(const GrabFailure& failure) {
    fd_.reset();
    {
      std::lock_guard lock(status_mutex_);
      if (failure.timeout) ++status_.timeouts;
      if (failure.bad_frame) ++status_.frames_bad;
    }
    set_disconnected(failure.why);
    throw DeviceError(name_ + ": " + failure.why);
  }

  CameraSourceSettings settings_;
  std::string name_ = "camera";
  sockaddr_in target_{};
  std::mutex grab_mutex_;  // one operation on the socket at a time
  std::atomic<bool> active_{false};
  UniqueFd fd_;
  scanner::WakeEvent wake_;
  mutable std::mutex status_mutex_;
  CameraStatus status_;
};

}  // namespace

std::unique_ptr<CameraSource> make_sim_camera_source() { return std::make_unique<SimCameraSource>(); }

}  // namespace pelletcell::camera
