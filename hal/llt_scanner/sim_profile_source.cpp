// The "sim" profile source: a TCP client of pelletcell-sim's profile stream on its own thread.
// The thread owns the socket; the public calls only set wishes (active, acquiring) under the
// mutex and wake it. Every failure - refused connect, closed link, bad frame - ends the
// connection and goes through the same backoff-and-reconnect path.
#include <poll.h>
#include <sys/socket.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <mutex>
#include <thread>

#include "core/common/error.h"
#include "hal/llt_scanner/profile_source_drivers.h"
#include "hal/llt_scanner/profile_stream.h"
#include "hal/llt_scanner/socket_util.h"

namespace pelletcell::scanner {
namespace {

// Two maximal frames: the receive buffer never has to grow.
constexpr std::size_t kReceiveBufferBytes = 2 * (kFrameHeaderBytes + kMaxFramePayloadBytes);

void check_settings(const ProfileSourceSettings& settings) {
  if (settings.driver != "sim") {
    throw ConfigError("scanner sim source: driver is '" + settings.driver + "', expected 'sim'");
  }
  if (settings.address.empty()) throw ConfigError("scanner sim source: scanner.address is empty");
  if (settings.port == 0) throw ConfigError("scanner sim source: scanner.port is 0");
  if (!(settings.timeout_ms > 0)) throw ConfigError("scanner sim source: timeout_ms must be > 0");
  if (settings.max_profiles == 0) throw ConfigError("scanner sim source: max_profiles must be > 0");
  if (!(settings.reconnect_min_ms > 0) || settings.reconnect_max_ms < settings.reconnect_min_ms) {
    throw ConfigError("scanner sim source: need 0 < reconnect_min_ms <= reconnect_max_ms");
  }
}

class SimProfileSource final : public ProfileSource {
 public:
  ~SimProfileSource() override { deactivate(); }

  void configure(const ProfileSourceSettings& settings) override {
    check_settings(settings);
    std::lock_guard lock(mutex_);
    if (thread_.joinable()) throw ConfigError("scanner sim source: configure() while active; deactivate first");
    try {
      target_ = resolve_ipv4(settings.address, settings.port);
    } catch (const DeviceError& e) {
      throw ConfigError(std::string("scanner sim source: ") + e.what());
    }
    settings_ = settings;
    status_ = ScannerStatus{};
    status_.state = ScannerState::inactive;
    kept_.clear();
  }

  void activate() override {
    std::lock_guard lock(mutex_);
    if (status_.state == ScannerState::unconfigured) {
      throw ConfigError("scanner sim source: activate() before configure()");
    }
    if (thread_.joinable()) return;
    status_.state = ScannerState::connecting;
    active_ = true;
    thread_ = std::thread([this] { run(); });
  }

  void deactivate() override {
    {
      std::lock_guard lock(mutex_);
      if (!thread_.joinable()) return;
      active_ = false;
      acquiring_ = false;
    }
    wake_.notify();
    thread_.join();
    std::lock_guard lock(mutex_);
    status_.state = ScannerState::inactive;
  }

  void start_acquisition() override {
    {
      std::lock_guard lock(mutex_);
      acquiring_ = true;
      have_counter_ = false;  // a new acquisition: no gap against the last one
    }
    wake_.notify();
  }

  void stop_acquisition() override {
    {
      std::lock_guard lock(mutex_);
      acquiring_ = false;
    }
    wake_.notify();
  }

  std::vector<Profile> take_profiles() override {
    std::lock_guard lock(mutex_);
    std::vector<Profile> out;
    out.swap(kept_);
    return out;
  }

  ScannerStatus status() const override {
    std::lock_guard lock(mutex_);
    ScannerStatus out = status_;
    out.buffered = kept_.size();
    return out;
  }

 private:
  void run() {
    double backoff_ms = settings_.reconnect_min_ms;
    while (is_active()) {
      std::string error;
      UniqueFd link = connect_with_timeout(target_, settings_.timeout_ms, error, [this] { return !is_active(); });
      if (link.valid()) {
        on_connected();
        backoff_ms = settings_.reconnect_min_ms;
        error = stream(link.get());
      }
      if (!is_active()) break;
      {
        std::lock_guard lock(mutex_);
        status_.state = ScannerState::reconnecting;
        status_.last_error = "scanner " + settings_.address + ":" + std::to_string(settings_.port) +
                             ": " + error;
      }
      wait_for_wake(backoff_ms);
      backoff_ms = std::min(backoff_ms * 2, settings_.reconnect_max_ms);
    }
  }

  bool is_active() const {
    std::lock_guard lock(mutex_);
    return active_;
  }

  void on_connected() {
    std::lock_guard lock(mutex_);
    ++status_.connects;
    status_.state = ScannerState::connected;
    have_counter_ = false;
    have_sequence_ = false;
  }

  void wait_for_wake(double ms) const {
    pollfd waiting{wake_.fd(), POLLIN, 0};
    if (::poll(&waiting, 1, static_cast<int>(ms)) > 0) wake_.drain();
  }

  // Runs one connection until it fails or the source is deactivated; returns why it ended.
  std::string stream(int fd) {
    receive_.resize(kReceiveBufferBytes);
    std::size_t filled = 0;
    bool sent_start = false;
    while (true) {
      bool want_acquiring = false;
      {
        std::lock_guard lock(mutex_);
        if (!active_) return "deactivated";
        want_acquiring = acquiring_;
        status_.state = want_acquiring ? ScannerState::acquiring : ScannerState::connected;
      }
      if (want_acquiring != sent_start) {
        const std::string_view line = want_acquiring ? kStartCommand : kStopCommand;
        if (!send_all(fd, line)) return "sending " + std::string(line.substr(0, line.size() - 1)) +
                                        " failed: " + errno_text(errno);
        sent_start = want_acquiring;
      }
      pollfd fds[2] = {{fd, POLLIN, 0}, {wake_.fd(), POLLIN, 0}};
      if (::poll(fds, 2, 200) < 0 && errno != EINTR) return "poll(): " + errno_text(errno);
      if (fds[1].revents & POLLIN) wake_.drain();
      if (!(fds[0].revents & (POLLIN | POLLHUP | POLLERR))) continue;
      const ssize_t got = ::recv(fd, receive_.data() + filled, receive_.size() - filled, MSG_DONTWAIT);
      if (got == 0) return "the server closed the connection";
      if (got < 0) {
        if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) continue;
        return "recv(): " + errno_text(errno);
      }
      const std::int64_t received_ns = monotonic_ns();
      filled += static_cast<std::size_t>(got);
      std::string bad;
      const std::size_t used = consume_frames(std::span(receive_.data(), filled), received_ns, bad);
      if (!bad.empty()) return bad;
      std::memmove(receive_.data(), receive_.data() + used, filled - used);
      filled -= used;
    }
  }

  // A command line is a few bytes; a server that cannot take them within timeout_ms is dead.
  bool send_all(int fd, std::string_view text) const {
    int waits_left = static_cast<int>(settings_.timeout_ms / 10) + 1;
    while (!text.empty()) {
      const ssize_t written = ::send(fd, text.data(), text.size(), MSG_NOSIGNAL);
      if (written < 0) {
        if (errno == EINTR) continue;
        if ((errno == EAGAIN || errno == EWOULDBLOCK) && waits_left-- > 0) {
          pollfd waiting{fd, POLLOUT, 0};
          ::poll(&waiting, 1, 10);
          continue;
        }
        if (errno == EAGAIN || errno == EWOULDBLOCK) errno = ETIMEDOUT;
        return false;
      }
      text.remove_prefix(static_cast<std::size_t>(written));
    }
    return true;
  }

  // Decodes every complete frame at the front of `bytes`; returns the bytes used. A frame that
  // does not parse sets `bad` (the connection is then dropped: the stream has lost its framing).
  std::size_t consume_frames(std::span<const std::uint8_t> bytes, std::int64_t received_ns,
                             std::string& bad) {
    std::size_t used = 0;
    while (bytes.size() - used >= kFrameHeaderBytes) {
      try {
        const FrameHeader header = parse_frame_header(bytes.subspan(used));
        const std::size_t frame_bytes = kFrameHeaderBytes + header.payload_bytes;
        if (bytes.size() - used < frame_bytes) break;
        Profile profile = decode_frame_payload(
            header, bytes.subspan(used + kFrameHeaderBytes, header.payload_bytes), settings_.scaling);
        profile.host_receive_ns = received_ns;
        keep(header, std::move(profile));
        used += frame_bytes;
      } catch (const ProtocolError& e) {
        std::lock_guard lock(mutex_);
        ++status_.frames_bad;
        bad = std::string("bad frame, reconnecting: ") + e.what();
        return used;
      }
    }
    return used;
  }

  void keep(const FrameHeader& header, Profile profile) {
    std::lock_guard lock(mutex_);
    if (have_sequence_ && header.sequence > last_sequence_ + 1) {
      status_.sequence_gaps += header.sequence - last_sequence_ - 1;
    }
    last_sequence_ = header.sequence;
    have_sequence_ = true;
    if (!acquiring_) return;  // in flight when STOP was asked for
    if (have_counter_) status_.lost += profiles_lost_between(last_counter_, profile.stamp.counter);
    last_counter_ = profile.stamp.counter;
    have_counter_ = true;
    if (kept_.size() >= settings_.max_profiles) {
      ++status_.dropped;
      status_.last_error = "scanner: profile buffer full (" + std::to_string(settings_.max_profiles) +
                           " profiles); take_profiles() was not called, newer profiles dropped";
      return;
    }
    kept_.push_back(std::move(profile));
    ++status_.profiles;
  }

  mutable std::mutex mutex_;
  ProfileSourceSettings settings_;
  sockaddr_in target_{};
  ScannerStatus status_;
  std::vector<Profile> kept_;
  bool active_ = false, acquiring_ = false;
  bool have_counter_ = false, have_sequence_ = false;
  std::uint32_t last_counter_ = 0;
  std::uint64_t last_sequence_ = 0;
  WakeEvent wake_;
  std::thread thread_;
  std::vector<std::uint8_t> receive_;  // thread only
};

}  // namespace

std::unique_ptr<ProfileSource> make_sim_profile_source() {
  return std::make_unique<SimProfileSource>();
}

}  // namespace pelletcell::scanner
