// The "aravis" camera source: a GigE Vision camera (or any camera Aravis opens) found by its
// address or device id (camera.address). The only translation unit that sees glib/Aravis.
//
// The camera runs free (continuous acquisition) into a small pool of buffers allocated once at
// connect; grab() throws away what is already queued and returns the next complete frame, so a
// frame is never older than one frame period plus its transfer when grab() began. Aravis's own
// stream thread receives the GVSP packets; no thread of ours.
//
// Failures as the sim source: a timeout, a lost control channel (heartbeat: the camera is gone
// or another host took it) or a grab with nothing but bad frames drop the link, and the next
// grab() connects again. The drop matters for GigE: a camera that stopped streaming has usually
// rebooted or dropped us after its heartbeat timeout, and only a new connection (control
// privilege, stream channel) brings it back. A bad frame alone (missing packets, not the format
// that was set) does not end the grab: it is counted and the grab waits for a good one within
// its deadline.
//
// Releasing a connection (AcquisitionStop, closing the stream channel, giving control back) is
// GVCP commands, and Aravis retries each unanswered one for ~2.5 s: 7.5 to 12.5 s against a
// camera that is gone (measured on loopback). So it runs on a short-lived thread of its own
// (it owns the Aravis objects, nothing of this source) and deactivate() / a failed grab return
// at once. Any connect in the process waits for every release still running (within its own
// time budget): a late "close the stream channel" or "give control back" from an old connection
// must not land on a camera that has come back and that a new connection has just set up.
#include <arv.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstring>
#include <mutex>
#include <string>
#include <thread>

#include "core/common/error.h"
#include "hal/camera/camera_source_drivers.h"
#include "hal/llt_scanner/socket_util.h"

namespace pelletcell::camera {
namespace {

using scanner::monotonic_ns;

constexpr int kBuffers = 4;             // in flight while one is converted; enough at any frame rate we grab at
constexpr std::int64_t kPopSliceUs = 20'000;  // deactivate() ends a grab within this

// GError to text, and frees it.
std::string take(GError*& error) {
  std::string text = error != nullptr ? error->message : "unknown error";
  g_clear_error(&error);
  return text;
}

const char* buffer_status_text(ArvBufferStatus status) {
  switch (status) {
    case ARV_BUFFER_STATUS_SUCCESS: return "complete";
    case ARV_BUFFER_STATUS_CLEARED: return "cleared";
    case ARV_BUFFER_STATUS_TIMEOUT: return "timed out while receiving";
    case ARV_BUFFER_STATUS_MISSING_PACKETS: return "missing packets";
    case ARV_BUFFER_STATUS_WRONG_PACKET_ID: return "wrong packet id";
    case ARV_BUFFER_STATUS_SIZE_MISMATCH: return "larger than the buffer";
    case ARV_BUFFER_STATUS_FILLING: return "still filling";
    case ARV_BUFFER_STATUS_ABORTED: return "aborted";
    default: return "failed";
  }
}

std::string hex(std::uint32_t value) {
  char text[16];
  std::snprintf(text, sizeof text, "0x%08x", value);
  return text;
}

// Connections being released in this process (any source), for connect to wait on.
struct Releases {
  std::mutex mutex;
  std::condition_variable done;
  int running = 0;
};
Releases& releases() {
  static Releases* all = new Releases;  // never destroyed: a release may outlive main()
  return *all;
}

// Stops (if asked) and frees a connection on its own detached thread.
void release_in_background(ArvCamera* camera, ArvStream* stream, bool stop_acquisition) {
  {
    std::lock_guard lock(releases().mutex);
    ++releases().running;
  }
  std::thread([camera, stream, stop_acquisition] {
    if (stop_acquisition) {
      GError* gerror = nullptr;
      arv_camera_stop_acquisition(camera, &gerror);
      g_clear_error(&gerror);
    }
    if (stream != nullptr) g_object_unref(stream);
    g_object_unref(camera);
    std::lock_guard lock(releases().mutex);
    --releases().running;
    releases().done.notify_all();
  }).detach();
}

// false when a release is still running at deadline (CLOCK_MONOTONIC ns).
bool wait_for_releases(std::int64_t deadline) {
  std::unique_lock lock(releases().mutex);
  while (releases().running > 0) {
    const std::int64_t left = deadline - monotonic_ns();
    if (left <= 0) return false;
    releases().done.wait_for(lock, std::chrono::nanoseconds(std::min<std::int64_t>(left, 20'000'000)));
  }
  return true;
}

struct GrabFailure {
  std::string why;
  bool timeout = false;
};

class AravisCameraSource final : public CameraSource {
 public:
  ~AravisCameraSource() override { deactivate(); }

  void configure(const CameraSourceSettings& settings) override {
    std::lock_guard grab_lock(grab_mutex_);
    if (settings.driver != "aravis") throw ConfigError("camera aravis source: driver is '" + settings.driver + "'");
    if (settings.address.empty())
      throw ConfigError("camera aravis source: camera.address is empty (an IP address or an Aravis device id)");
    if (!(settings.timeout_ms > 0)) throw ConfigError("camera aravis source: timeout_ms must be > 0");
    if (!(settings.exposure_us > 0)) throw ConfigError("camera aravis source: exposure_us must be > 0");
    if (active_.load()) throw ConfigError("camera aravis source: configure() while active; deactivate first");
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
      if (status_.state == CameraState::unconfigured)
        throw ConfigError("camera aravis source: activate() before configure()");
    }
    if (active_.exchange(true)) return;
    std::string error;
    const std::int64_t deadline = monotonic_ns() + static_cast<std::int64_t>(settings_.timeout_ms * 1e6);
    if (!connect(error, deadline)) set_disconnected(error);
  }

  void deactivate() override {
    if (!active_.exchange(false)) return;
    std::lock_guard grab_lock(grab_mutex_);  // a grab in progress sees !active_ within kPopSliceUs
    disconnect(true);
    std::lock_guard lock(status_mutex_);
    status_.state = CameraState::inactive;
  }

  CameraFrame grab(double timeout_ms) override {
    std::lock_guard grab_lock(grab_mutex_);
    if (!active_.load()) throw DeviceError(name_ + ": grab() while not active");
    if (!(timeout_ms > 0)) throw DeviceError(name_ + ": grab timeout must be > 0 ms");
    const std::int64_t deadline = monotonic_ns() + static_cast<std::int64_t>(timeout_ms * 1e6);
    std::string error;
    if (camera_ == nullptr && !connect(error, deadline)) fail({error, false});
    // Frames taken before this grab began answer nobody: back into the pool.
    while (ArvBuffer* stale = arv_stream_try_pop_buffer(stream_)) arv_stream_push_buffer(stream_, stale);
    int bad = 0;
    std::string last_bad;
    while (true) {
      if (!active_.load()) fail({"deactivated during grab"});
      if (control_lost_.load()) fail({"control channel lost (no heartbeat answer: camera gone, rebooted or taken)"});
      const std::int64_t left_us = (deadline - monotonic_ns()) / 1000;
      if (left_us <= 0) {
        std::string why = "no frame within the timeout";
        if (bad > 0)
          why = "no good frame within the timeout (" + std::to_string(bad) + " bad, last: " + last_bad + ")";
        fail({why, true});
      }
      ArvBuffer* buffer = arv_stream_timeout_pop_buffer(stream_, static_cast<guint64>(std::min(left_us, kPopSliceUs)));
      if (buffer == nullptr) continue;
      CameraFrame frame;
      const bool ok = convert(buffer, frame, last_bad);
      arv_stream_push_buffer(stream_, buffer);
      if (!ok) {
        ++bad;
        std::lock_guard lock(status_mutex_);
        ++status_.frames_bad;
        continue;
      }
      frame.host_receive_ns = monotonic_ns();
      std::lock_guard lock(status_mutex_);
      ++status_.frames;
      return frame;
    }
  }

  CameraStatus status() const override {
    std::lock_guard lock(status_mutex_);
    return status_;
  }

 private:
  static void on_control_lost(ArvGvDevice*, gpointer self) {
    // Aravis's heartbeat thread: only the flag, the grab thread acts on it.
    static_cast<AravisCameraSource*>(self)->control_lost_.store(true);
  }

  // Opens the camera and starts it streaming into the pool. false with the cause in error.
  bool connect(std::string& error, std::int64_t deadline) {
    if (!wait_for_releases(deadline)) {
      error = "a previous connection is still being released (the camera does not answer)";
      return false;
    }
    GError* gerror = nullptr;
    ArvCamera* camera = arv_camera_new(settings_.address.c_str(), &gerror);
    if (camera == nullptr) {
      error = "cannot open: " + take(gerror);
      return false;
    }
    camera_ = camera;
    control_lost_.store(false);
    device_ = arv_camera_get_device(camera_);
    g_signal_connect(device_, "control-lost", G_CALLBACK(on_control_lost), this);
    if (!setup(error)) {
      disconnect(true);
      return false;
    }
    std::lock_guard lock(status_mutex_);
    ++status_.connects;
    status_.state = CameraState::connected;
    return true;
  }

  bool setup(std::string& error) {
    GError* gerror = nullptr;
    const auto failed = [&](const std::string& what) {
      if (gerror == nullptr) return false;
      error = what + ": " + take(gerror);
      return true;
    };
    // A connection dropped after a timeout leaves the camera acquiring (no AcquisitionStop went
    // to a camera that may be gone), and so may another host that lost it. A camera that still
    // acquires keeps sending to the stream channel it started with, so the stream set up below
    // would never see a frame: stop it first. Aravis's fake camera does exactly that (measured:
    // 1 in 4 reconnects after a timeout got no frame). Its error is not ours to report.
    arv_camera_stop_acquisition(camera_, &gerror);
    g_clear_error(&gerror);
    // Mono8 is what CameraFrame holds; Mono16 (top byte kept) when the camera has no Mono8.
    if (arv_camera_is_enumeration_entry_available(camera_, "PixelFormat", "Mono8", nullptr)) {
      pixel_format_ = ARV_PIXEL_FORMAT_MONO_8;
    } else if (arv_camera_is_enumeration_entry_available(camera_, "PixelFormat", "Mono16", nullptr)) {
      pixel_format_ = ARV_PIXEL_FORMAT_MONO_16;
    } else {
      error = "the camera offers neither Mono8 nor Mono16 (colour and packed formats are not supported)";
      return false;
    }
    arv_camera_set_pixel_format(camera_, pixel_format_, &gerror);
    if (failed("setting the pixel format")) return false;
    exposure_us_ = 0;
    if (arv_camera_is_exposure_time_available(camera_, nullptr)) {
      if (arv_camera_is_exposure_auto_available(camera_, nullptr)) {
        arv_camera_set_exposure_time_auto(camera_, ARV_AUTO_OFF, &gerror);
        if (failed("switching auto exposure off")) return false;
      }
      double low = 0, high = 0;
      arv_camera_get_exposure_time_bounds(camera_, &low, &high, &gerror);
      if (failed("reading the exposure range")) return false;
      if (settings_.exposure_us < low || settings_.exposure_us > high) {
        error = "camera.exposure_us " + std::to_string(settings_.exposure_us) + " is outside the camera's range [" +
                std::to_string(low) + ", " + std::to_string(high) + "] us";
        return false;
      }
      arv_camera_set_exposure_time(camera_, settings_.exposure_us, &gerror);
      if (failed("setting the exposure")) return false;
      exposure_us_ = arv_camera_get_exposure_time(camera_, &gerror);  // what the camera made of it
      if (failed("reading the exposure back")) return false;
    }
    arv_camera_set_acquisition_mode(camera_, ARV_ACQUISITION_MODE_CONTINUOUS, &gerror);
    if (failed("setting continuous acquisition")) return false;
    const gint payload = arv_camera_get_payload(camera_, &gerror);
    if (failed("reading the payload size")) return false;
    if (payload <= 0) {
      error = "the camera reports a payload of " + std::to_string(payload) + " bytes";
      return false;
    }
    stream_ = arv_camera_create_stream(camera_, nullptr, nullptr, &gerror);
    if (stream_ == nullptr) {
      error = "cannot create the stream: " + take(gerror);
      return false;
    }
    for (int i = 0; i < kBuffers; ++i) arv_stream_push_buffer(stream_, arv_buffer_new(static_cast<std::size_t>(payload), nullptr));
    arv_camera_start_acquisition(camera_, &gerror);
    if (failed("starting acquisition")) return false;
    return true;
  }

  // Hands the connection to a releasing thread: stop (when asked and the camera may still
  // answer), then free the stream (its buffers with it) and the camera (Aravis gives the control
  // privilege back). stop_camera false after a timeout or a lost channel.
  void disconnect(bool stop_camera) {
    if (camera_ == nullptr) return;
    g_signal_handlers_disconnect_by_data(device_, this);  // no callback into this source after
    release_in_background(camera_, stream_, stop_camera && stream_ != nullptr && !control_lost_.load());
    stream_ = nullptr;
    camera_ = nullptr;
    device_ = nullptr;
  }

  // One popped buffer into frame. false (the cause in why) for a frame that is not complete or
  // not what was asked for.
  bool convert(ArvBuffer* buffer, CameraFrame& frame, std::string& why) const {
    const ArvBufferStatus status = arv_buffer_get_status(buffer);
    const std::string id = std::to_string(arv_buffer_get_frame_id(buffer));
    if (status != ARV_BUFFER_STATUS_SUCCESS) {
      why = "frame " + id + " " + buffer_status_text(status);
      return false;
    }
    if (arv_buffer_get_payload_type(buffer) != ARV_BUFFER_PAYLOAD_TYPE_IMAGE) {
      why = "frame " + id + " is not an image";
      return false;
    }
    const ArvPixelFormat format = arv_buffer_get_image_pixel_format(buffer);
    const int width = arv_buffer_get_image_width(buffer);
    const int height = arv_buffer_get_image_height(buffer);
    if (format != pixel_format_ || width <= 0 || height <= 0) {
      why = "frame " + id + " has pixel format " + hex(format) + " (set: " + hex(pixel_format_) + "), " +
            std::to_string(width) + "x" + std::to_string(height);
      return false;
    }
    std::size_t size = 0;
    const auto* data = static_cast<const std::uint8_t*>(arv_buffer_get_image_data(buffer, &size));
    const std::size_t pixels = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
    const std::size_t bytes_per_pixel = format == ARV_PIXEL_FORMAT_MONO_16 ? 2 : 1;
    if (data == nullptr || size < pixels * bytes_per_pixel) {
      why = "frame " + id + " holds " + std::to_string(size) + " bytes for " + std::to_string(width) + "x" +
            std::to_string(height);
      return false;
    }
    frame.width = width;
    frame.height = height;
    frame.pixels.resize(pixels);
    if (bytes_per_pixel == 1) {
      std::memcpy(frame.pixels.data(), data, pixels);
    } else {
      // GigE Vision Mono16 is little-endian; the top byte is the 8-bit grey.
      for (std::size_t i = 0; i < pixels; ++i) frame.pixels[i] = data[2 * i + 1];
    }
    frame.counter = arv_buffer_get_frame_id(buffer);
    frame.exposure_us = exposure_us_;
    frame.capture_ns = static_cast<std::int64_t>(arv_buffer_get_timestamp(buffer));
    return true;
  }

  void set_disconnected(const std::string& error) {
    std::lock_guard lock(status_mutex_);
    status_.state = CameraState::disconnected;
    status_.last_error = name_ + ": " + error;
  }

  [[noreturn]] void fail(const GrabFailure& failure) {
    // A timeout or a lost channel: the camera may be gone; no AcquisitionStop to wait on.
    disconnect(false);
    {
      std::lock_guard lock(status_mutex_);
      if (failure.timeout) ++status_.timeouts;
    }
    set_disconnected(failure.why);
    throw DeviceError(name_ + ": " + failure.why);
  }

  CameraSourceSettings settings_;
  std::string name_ = "camera aravis";
  std::mutex grab_mutex_;  // one operation on the camera at a time
  std::atomic<bool> active_{false};
  std::atomic<bool> control_lost_{false};
  ArvCamera* camera_ = nullptr;
  ArvDevice* device_ = nullptr;  // camera_'s, for the control-lost signal
  ArvStream* stream_ = nullptr;
  ArvPixelFormat pixel_format_ = ARV_PIXEL_FORMAT_MONO_8;
  double exposure_us_ = 0;
  mutable std::mutex status_mutex_;
  CameraStatus status_;
};

}  // namespace

std::unique_ptr<CameraSource> make_aravis_camera_source() { return std::make_unique<AravisCameraSource>(); }

}  // namespace pelletcell::camera
