// The "llt" profile source: a scanCONTROL over GigE Vision through Aravis. The only translation
// unit that sees Aravis/glib. Three threads touch it:
//  - ours (run): connects, writes the configuration, starts/stops acquisition, decodes the pooled
//    buffers in arrival order, keeps the profiles, reconnects with backoff after any failure;
//  - Aravis's stream thread ("new-buffer" signal): pops the buffer, copies its bytes into a free
//    slot of our preallocated pool and hands the buffer straight back to Aravis. Nothing else:
//    a slow decode or a slow take_profiles() can never stall the packet receiver;
//  - Aravis's heartbeat thread ("control-lost" signal): sets a flag, our thread acts on it.
// Failures map onto the states of the sim source: anything that ends a connection -> reconnecting
// with the cause in last_error, backoff from reconnect_min_ms doubling to reconnect_max_ms.
#include <arv.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <sstream>
#include <thread>

#include "core/common/error.h"
#include "hal/llt_scanner/llt_profile_source.h"
#include "hal/llt_scanner/socket_util.h"

namespace pelletcell::scanner {
namespace {

constexpr int kServeSliceMs = 50;         // longest wait before wishes/control-lost are looked at

std::string take(GError*& error) {
  std::string text = error != nullptr && error->message != nullptr ? error->message : "unknown error";
  g_clear_error(&error);
  return text;
}

std::string hex(std::uint64_t value) {
  std::ostringstream out;
  out << "0x" << std::hex << value;
  return out.str();
}

void check_settings(const ProfileSourceSettings& settings) {
  if (settings.driver != "llt") {
    throw ConfigError("scanner llt source: driver is '" + settings.driver + "', expected 'llt'");
  }
  if (settings.address.empty())
    throw ConfigError("scanner llt source: scanner.address is empty (a GigE Vision device id or IPv4 address)");
  if (!(settings.timeout_ms > 0)) throw ConfigError("scanner llt source: timeout_ms must be > 0");
  if (settings.max_profiles == 0) throw ConfigError("scanner llt source: max_profiles must be > 0");
  if (!(settings.reconnect_min_ms > 0) || settings.reconnect_max_ms < settings.reconnect_min_ms) {
    throw ConfigError("scanner llt source: need 0 < reconnect_min_ms <= reconnect_max_ms");
  }
}

// One copy of a GVSP payload, filled on Aravis's stream thread, decoded on ours.
struct PoolSlot {
  std::vector<std::uint8_t> bytes;  // payload-sized at connect, never grown afterwards
  std::size_t size = 0;
  std::int64_t host_ns = 0;
};

class AravisLltSource final : public LltProfileSource {
 public:
  explicit AravisLltSource(LltSettings llt) : llt_(std::move(llt)) { check_llt_settings(llt_); }
  ~AravisLltSource() override { deactivate(); }

  void configure(const ProfileSourceSettings& settings) override {
    check_settings(settings);
    std::lock_guard lock(mutex_);
    if (thread_.joinable()) throw ConfigError("scanner llt source: configure() while active; deactivate first");
    settings_ = settings;
    status_ = ScannerStatus{};
    status_.state = ScannerState::inactive;
    stats_ = LltStatistics{};
    tracker_ = llt::SequenceTracker{};
    kept_.clear();
    std::lock_guard pool_lock(pool_mutex_);
    pool_copied_ = pool_incomplete_ = pool_overruns_ = 0;
  }

  void activate() override {
    std::lock_guard lock(mutex_);
    if (status_.state == ScannerState::unconfigured) {
      throw ConfigError("scanner llt source: activate() before configure()");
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
    wake();
    thread_.join();
    std::lock_guard lock(mutex_);
    status_.state = ScannerState::inactive;
  }

  void start_acquisition() override {
    {
      std::lock_guard lock(mutex_);
      acquiring_ = true;
    }
    wake();
  }

  void stop_acquisition() override {
    {
      std::lock_guard lock(mutex_);
      acquiring_ = false;
    }
    wake();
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
    {
      std::lock_guard pool_lock(pool_mutex_);
      out.dropped += pool_overruns_;
    }
    return out;
  }

  LltStatistics statistics() const override {
    std::lock_guard lock(mutex_);
    LltStatistics out = stats_;
    out.sequence = tracker_.totals();
    std::lock_guard pool_lock(pool_mutex_);
    out.buffers = pool_copied_;
    out.buffers_incomplete = pool_incomplete_;
    out.pool_overruns = pool_overruns_;
    return out;
  }

 private:
  // ---- our thread ------------------------------------------------------------------------
  void run() {
    double backoff_ms = settings_.reconnect_min_ms;
    while (is_active()) {
      std::string error;
      if (connect(error)) {
        backoff_ms = settings_.reconnect_min_ms;
        error = serve();
      }
      disconnect();
      if (!is_active()) break;
      {
        std::lock_guard lock(mutex_);
        status_.state = ScannerState::reconnecting;
        status_.last_error = "scanner llt " + settings_.address + ": " + error;
      }
      wait_for_wake(backoff_ms);
      backoff_ms = std::min(backoff_ms * 2, settings_.reconnect_max_ms);
    }
  }

  bool is_active() const {
    std::lock_guard lock(mutex_);
    return active_;
  }

  void wake() {
    {
      std::lock_guard lock(pool_mutex_);
      woken_ = true;
    }
    pool_cv_.notify_all();
  }

  void wait_for_wake(double ms) {
    std::unique_lock lock(pool_mutex_);
    pool_cv_.wait_for(lock, std::chrono::microseconds(static_cast<std::int64_t>(ms * 1000)), [this] { return woken_; });
    woken_ = false;
  }

  // Opens the device, writes the configuration, creates the stream and the pools. false with
  // the cause in error (the caller disconnects).
  bool connect(std::string& error) {
    GError* gerror = nullptr;
    camera_ = arv_camera_new(settings_.address.c_str(), &gerror);
    if (camera_ == nullptr) {
      error = "no GigE Vision device answered as '" + settings_.address + "' (" + take(gerror) +
              "); check scanner.address (device id or IPv4 address) and the link";
      return false;
    }
    device_ = arv_camera_get_device(camera_);
    control_lost_.store(false);
    if (ARV_IS_GV_DEVICE(device_)) g_signal_connect(device_, "control-lost", G_CALLBACK(on_control_lost), this);
    std::string vendor;
    std::string device = describe(vendor);
    if (!vendor_matches(vendor)) {
      error = "the device is '" + device + "', not a scanCONTROL (expected vendor '" + llt_.expected_vendor +
              "'; LltSettings::expected_vendor empty skips this check)";
      return false;
    }
    // A sensor left acquiring (a connection that ended on a lost control channel sends no
    // AcquisitionStop; another host may have lost it) keeps streaming to its old destination
    // and the stream set up below would see nothing: stop it before configuring. Its error is
    // not ours to report (a sensor that is not acquiring may refuse the command).
    arv_camera_stop_acquisition(camera_, &gerror);
    g_clear_error(&gerror);
    if (!write_configuration(error)) return false;
    const guint payload = arv_camera_get_payload(camera_, &gerror);
    if (gerror != nullptr || payload == 0) {
      error = "reading the payload size failed: " + (gerror ? take(gerror) : std::string("0 bytes"));
      return false;
    }
    if (llt_.format.kind == llt::PayloadKind::container) {
      const std::size_t expected = llt::payload_unit_bytes(llt_.format) * llt_.profiles_per_container;
      if (payload != expected) {
        error = "the device reports a payload of " + std::to_string(payload) + " bytes, the container layout needs " +
                std::to_string(expected) + " (" + std::to_string(llt_.profiles_per_container) + " rows of " +
                std::to_string(llt::payload_unit_bytes(llt_.format)) + " bytes)";
        return false;
      }
    }
    stream_ = arv_camera_create_stream(camera_, nullptr, nullptr, &gerror);
    if (stream_ == nullptr) {
      error = "creating the GVSP stream failed: " + take(gerror);
      return false;
    }
    {
      std::lock_guard lock(pool_mutex_);
      slots_.assign(llt_.pool_buffers, PoolSlot{});
      free_.clear();
      ready_.clear();
      for (std::size_t i = 0; i < slots_.size(); ++i) {
        slots_[i].bytes.resize(payload);
        free_.push_back(i);
      }
    }
    for (std::size_t i = 0; i < llt_.aravis_buffers; ++i) arv_stream_push_buffer(stream_, arv_buffer_new_allocate(payload));
    g_signal_connect(stream_, "new-buffer", G_CALLBACK(on_new_buffer), this);
    arv_stream_set_emit_signals(stream_, TRUE);
    std::lock_guard lock(mutex_);
    ++status_.connects;
    status_.state = ScannerState::connected;
    stats_.payload_bytes = payload;
    stats_.device = std::move(device);
    return true;
  }

  bool vendor_matches(const std::string& vendor) const {
    if (llt_.expected_vendor.empty()) return true;
    const auto lower = [](std::string text) {
      std::transform(text.begin(), text.end(), text.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
      return text;
    };
    return lower(vendor).find(lower(llt_.expected_vendor)) != std::string::npos;
  }

  std::string describe(std::string& vendor) {
    GError* gerror = nullptr;
    std::string out;
    const char* vendor_name = arv_camera_get_vendor_name(camera_, &gerror);
    g_clear_error(&gerror);
    vendor = vendor_name != nullptr ? vendor_name : "";
    for (const char* (*get)(ArvCamera*, GError**) :
         {arv_camera_get_vendor_name, arv_camera_get_model_name, arv_camera_get_device_serial_number}) {
      const char* value = get(camera_, &gerror);
      g_clear_error(&gerror);
      if (!out.empty()) out += " ";
      out += value != nullptr ? value : "?";
    }
    return out;
  }

  bool write_register(const char* name, std::uint64_t address, std::uint32_t value, std::string& error) {
    if (address == 0) return true;
    GError* gerror = nullptr;
    if (arv_device_write_register(device_, address, value, &gerror)) return true;
    error = std::string("writing register ") + name + " (" + hex(address) + ") = " + std::to_string(value) +
            " failed: " + take(gerror) + "; not a scanCONTROL, or its register map differs (docs/llt-driver.md)";
    return false;
  }

  bool set_feature(const char* what, bool ok, GError*& gerror, std::string& error) {
    if (ok && gerror == nullptr) return true;
    error = std::string("setting ") + what + " failed: " + take(gerror);
    return false;
  }

  bool write_configuration(std::string& error) {
    GError* gerror = nullptr;
    const LltRegisters& r = llt_.registers;
    if (llt_.heartbeat_timeout_ms > 0 &&
        !write_register("heartbeat timeout", r.heartbeat_timeout, llt_.heartbeat_timeout_ms, error))
      return false;
    if (!write_register("exposure", r.exposure, llt_register_steps(llt_.exposure_us, "exposure"), error)) return false;
    if (!write_register("idle", r.idle, llt_register_steps(llt_.idle_us, "idle"), error)) return false;
    if (llt_.trigger_value && !write_register("trigger", r.trigger, *llt_.trigger_value, error)) return false;
    if (llt_.laser_power_value && !write_register("laser power", r.laser_power, *llt_.laser_power_value, error))
      return false;
    if (llt_.rearrangement_value && !write_register("rearrangement", r.rearrangement, *llt_.rearrangement_value, error))
      return false;
    if (!llt_.transmission_value.empty()) {
      arv_camera_set_string(camera_, llt_.transmission_feature.c_str(), llt_.transmission_value.c_str(), &gerror);
      const std::string what = llt_.transmission_feature + " = " + llt_.transmission_value;
      if (!set_feature(what.c_str(), true, gerror, error)) return false;
    }
    if (llt_.format.kind == llt::PayloadKind::container) {
      const auto width = static_cast<gint64>(llt::payload_unit_bytes(llt_.format) / 2);
      arv_camera_set_pixel_format_from_string(camera_, "Mono16", &gerror);
      if (!set_feature("PixelFormat = Mono16", true, gerror, error)) return false;
      arv_camera_set_integer(camera_, "Width", width, &gerror);
      if (!set_feature(("Width = " + std::to_string(width)).c_str(), true, gerror, error)) return false;
      arv_camera_set_integer(camera_, "Height", static_cast<gint64>(llt_.profiles_per_container), &gerror);
      if (!set_feature(("Height = " + std::to_string(llt_.profiles_per_container)).c_str(), true, gerror, error))
        return false;
    }
    if (llt_.packet_size > 0) {
      arv_camera_gv_set_packet_size(camera_, static_cast<gint>(llt_.packet_size), &gerror);
      if (!set_feature(("GevSCPSPacketSize = " + std::to_string(llt_.packet_size)).c_str(), true, gerror, error))
        return false;
    }
    arv_camera_set_acquisition_mode(camera_, ARV_ACQUISITION_MODE_CONTINUOUS, &gerror);
    return set_feature("AcquisitionMode = Continuous", true, gerror, error);
  }

  // Runs one connection until it fails or the source is deactivated; returns why it ended.
  std::string serve() {
    bool started = false;
    auto last_buffer = std::chrono::steady_clock::now();
    std::vector<std::size_t> batch;
    while (true) {
      bool want = false;
      {
        std::lock_guard lock(mutex_);
        if (!active_) return "deactivated";
        want = acquiring_;
      }
      if (control_lost_.load()) {
        std::lock_guard lock(mutex_);
        ++stats_.control_lost;
        return "control channel lost (no heartbeat answer: sensor gone, rebooted or taken by another host)";
      }
      if (want != started) {
        GError* gerror = nullptr;
        if (want) {
          arv_camera_start_acquisition(camera_, &gerror);
          if (gerror != nullptr) return "starting acquisition failed: " + take(gerror);
          last_buffer = std::chrono::steady_clock::now();
        } else {
          arv_camera_stop_acquisition(camera_, &gerror);
          if (gerror != nullptr) return "stopping acquisition failed: " + take(gerror);
        }
        started = want;
        std::lock_guard lock(mutex_);
        tracker_.reset();  // a new acquisition (or a pause): no gap against the last profile
        status_.state = started ? ScannerState::acquiring : ScannerState::connected;
      }
      {
        std::unique_lock lock(pool_mutex_);
        pool_cv_.wait_for(lock, std::chrono::milliseconds(kServeSliceMs), [this] { return woken_ || !ready_.empty(); });
        woken_ = false;
        batch.assign(ready_.begin(), ready_.end());
        ready_.clear();
      }
      for (const std::size_t slot : batch) {
        if (started) decode(slots_[slot]);  // in flight when STOP was asked for: discarded
        std::lock_guard lock(pool_mutex_);
        free_.push_back(slot);
      }
      const auto now = std::chrono::steady_clock::now();
      if (!batch.empty()) last_buffer = now;
      if (started && llt_.stream_timeout_ms > 0 &&
          std::chrono::duration<double, std::milli>(now - last_buffer).count() > llt_.stream_timeout_ms) {
        std::lock_guard lock(mutex_);
        ++stats_.stream_timeouts;
        return "no profile buffer for " + std::to_string(static_cast<long>(llt_.stream_timeout_ms)) +
               " ms while acquiring (stream_timeout_ms)";
      }
    }
  }

  void decode(const PoolSlot& slot) {
    std::vector<Profile> profiles;
    try {
      if (slot.size > slot.bytes.size())
        throw ProtocolError("a buffer of " + std::to_string(slot.size) + " bytes, more than the device's payload size " +
                            std::to_string(slot.bytes.size()));
      profiles = llt::decode_payload(std::span(slot.bytes.data(), slot.size), llt_.format, settings_.scaling);
    } catch (const ProtocolError& e) {
      std::lock_guard lock(mutex_);
      ++stats_.payloads_bad;
      ++status_.frames_bad;
      status_.last_error = std::string("scanner llt: a buffer did not decode (") + e.what() +
                           "); the transfer mode/points/layout settings do not match the sensor";
      return;
    }
    // A container arrives when its last row is done: the earlier rows were measured before it by
    // their shutter-time difference, so each profile gets the receive time it would have had.
    const double last_mid_s = llt::shutter_times(profiles.back().stamp).mid_s;
    std::lock_guard lock(mutex_);
    for (Profile& profile : profiles) {
      double before_last_s = last_mid_s - llt::shutter_times(profile.stamp).mid_s;
      if (before_last_s < -kSensorClockWrapS / 2) before_last_s += kSensorClockWrapS;
      if (before_last_s > kSensorClockWrapS / 2) before_last_s -= kSensorClockWrapS;
      profile.host_receive_ns = slot.host_ns - static_cast<std::int64_t>(std::llround(before_last_s * 1e9));
      const llt::SequenceStep step = tracker_.observe(profile.stamp);
      if (step.duplicate) continue;
      if (kept_.size() >= settings_.max_profiles) {
        ++status_.dropped;
        status_.last_error = "scanner: profile buffer full (" + std::to_string(settings_.max_profiles) +
                             " profiles); take_profiles() was not called, newer profiles dropped";
        continue;
      }
      kept_.push_back(std::move(profile));
      ++status_.profiles;
    }
    status_.lost = tracker_.totals().lost;
  }

  // Stops acquisition (unless the sensor is known gone: each GVCP command to it would cost
  // Aravis's retries), then releases the stream - which joins Aravis's stream thread, so no
  // callback runs afterwards - and the device (Aravis gives the control privilege back).
  void disconnect() {
    if (camera_ == nullptr) return;
    if (stream_ != nullptr) {
      arv_stream_set_emit_signals(stream_, FALSE);
      if (!control_lost_.load()) {
        GError* gerror = nullptr;
        arv_camera_stop_acquisition(camera_, &gerror);
        g_clear_error(&gerror);
      }
      g_signal_handlers_disconnect_by_data(stream_, this);
      g_object_unref(stream_);
      stream_ = nullptr;
    }
    if (device_ != nullptr) g_signal_handlers_disconnect_by_data(device_, this);
    g_object_unref(camera_);
    camera_ = nullptr;
    device_ = nullptr;
    std::lock_guard lock(pool_mutex_);
    ready_.clear();
  }

  // ---- Aravis's threads --------------------------------------------------------------------
  static void on_control_lost(ArvGvDevice*, gpointer self) {
    static_cast<AravisLltSource*>(self)->control_lost_.store(true);
    static_cast<AravisLltSource*>(self)->wake();
  }

  static void on_new_buffer(ArvStream* stream, gpointer self) {
    static_cast<AravisLltSource*>(self)->copy_out(stream);
  }

  void copy_out(ArvStream* stream) {
    ArvBuffer* buffer = arv_stream_try_pop_buffer(stream);
    if (buffer == nullptr) return;
    const std::int64_t host_ns = monotonic_ns();
    if (arv_buffer_get_status(buffer) != ARV_BUFFER_STATUS_SUCCESS) {
      {
        std::lock_guard lock(pool_mutex_);
        ++pool_incomplete_;
      }
      arv_stream_push_buffer(stream, buffer);
      return;
    }
    std::size_t slot = 0;
    {
      std::lock_guard lock(pool_mutex_);
      if (free_.empty()) {
        ++pool_overruns_;
        arv_stream_push_buffer(stream, buffer);
        return;
      }
      slot = free_.back();
      free_.pop_back();
    }
    std::size_t size = 0;
    const auto* data = static_cast<const std::uint8_t*>(arv_buffer_get_data(buffer, &size));
    PoolSlot& target = slots_[slot];
    // A payload larger than the device announced: only its size is kept, decode() refuses it.
    const std::size_t copied = std::min(size, target.bytes.size());
    if (data != nullptr) std::copy_n(data, copied, target.bytes.data());
    target.size = data != nullptr ? size : 0;
    target.host_ns = host_ns;
    arv_stream_push_buffer(stream, buffer);
    {
      std::lock_guard lock(pool_mutex_);
      ready_.push_back(slot);
      ++pool_copied_;
    }
    pool_cv_.notify_all();
  }

  const LltSettings llt_;

  mutable std::mutex mutex_;  // settings_, status_, stats_, tracker_, kept_, wishes
  ProfileSourceSettings settings_;
  ScannerStatus status_;
  LltStatistics stats_;
  llt::SequenceTracker tracker_;
  std::vector<Profile> kept_;
  bool active_ = false, acquiring_ = false;

  mutable std::mutex pool_mutex_;  // free_, ready_, woken_, pool_* counters (slot bytes: owner only)
  std::condition_variable pool_cv_;
  std::vector<PoolSlot> slots_;
  std::vector<std::size_t> free_;
  std::deque<std::size_t> ready_;
  bool woken_ = false;
  std::uint64_t pool_copied_ = 0, pool_incomplete_ = 0, pool_overruns_ = 0;

  std::atomic<bool> control_lost_{false};
  ArvCamera* camera_ = nullptr;  // our thread only
  ArvDevice* device_ = nullptr;
  ArvStream* stream_ = nullptr;
  std::thread thread_;
};

}  // namespace

std::unique_ptr<LltProfileSource> make_llt_profile_source(const LltSettings& llt) {
  return std::make_unique<AravisLltSource>(llt);
}

bool llt_driver_available() { return true; }

}  // namespace pelletcell::scanner
