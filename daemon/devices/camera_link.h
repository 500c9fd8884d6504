#pragma once
// The daemon's camera (docs/camera.md, "The daemon side"): a hal/camera CameraSource driven by a
// thread of its own, so a slow or dead camera never blocks the controller or the RSI thread.
// The camera is optional: disabled (camera.enabled false) means no source and no thread; a
// source that cannot be made (aravis not built, a bad replay directory) is `faulted`; a camera
// that is down is `connecting` / `reconnecting` with the cause in last_error, retried with
// backoff. None of these is ever a fault of the cell.
//
// The thread grabs a frame every idle_grab_interval_ms (that keeps latest() recent and notices a
// dead link) and at once when grab_fresh() waits for one. Times are CLOCK_MONOTONIC ns
// (std::chrono::steady_clock), the clock of CameraFrame::host_receive_ns.
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "core/config/cell_config.h"
#include "hal/camera/camera_frame.h"
#include "hal/camera/camera_source.h"

namespace pelletcell::devices {

enum class CameraLinkState : std::uint8_t {
  disabled,      // camera.enabled false: nothing runs
  connecting,    // started, no frame yet (cause of the last failure in last_error)
  connected,     // the last grab gave a frame
  reconnecting,  // had frames, the last grab failed; retried with backoff
  faulted,       // the source could not be made or configured; not retried
};
const char* to_string(CameraLinkState state);

struct CameraLinkSettings {
  bool enabled = false;
  camera::CameraSourceSettings source;
  // A frame this often while nobody asks: each one costs the sim a render (~40 ms of CPU).
  double idle_grab_interval_ms = 1000;
  double backoff_min_ms = 100, backoff_max_ms = 2000;  // between failed grabs, doubling
};

// From the cell file's camera section. Replay loops: the daemon runs longer than a directory lasts.
CameraLinkSettings camera_link_settings_from(const CameraSpec& camera);

struct CameraLinkStatus {
  CameraLinkState state = CameraLinkState::disabled;
  std::string device;          // "camera 127.0.0.1:32002", "" when disabled
  std::uint64_t frames = 0;    // grabbed since start()
  std::uint64_t failures = 0;  // grabs that failed
  std::string last_error;      // empty until something failed; kept after recovery
  int width = 0, height = 0;   // of the latest frame
  std::uint64_t counter = 0;   // the device's counter of the latest frame
  std::optional<double> latest_age_ms;  // since the latest frame was complete
};

class CameraLink {
 public:
  using SourceFactory = std::function<std::unique_ptr<camera::CameraSource>(const camera::CameraSourceSettings&)>;

  explicit CameraLink(SourceFactory make_source = {});  // empty: camera::make_camera_source
  ~CameraLink();                                        // stop()
  CameraLink(const CameraLink&) = delete;
  CameraLink& operator=(const CameraLink&) = delete;

  // Never throws for the camera's sake: a source that cannot be made leaves the link faulted
  // (logged). Starts the thread unless disabled or faulted. Only once per link.
  void start(const CameraLinkSettings& settings);
  void stop();  // ends the thread (a grab in progress ends within ~50 ms; a connect within its timeout)

  CameraLinkStatus status() const;
  std::optional<camera::CameraFrame> latest() const;
  // A frame whose grab began at or after after_ns, waiting at most timeout_ms (the thread is
  // woken to grab one now). nullopt: disabled, faulted, stopped, or none in time.
  std::optional<camera::CameraFrame> grab_fresh(std::int64_t after_ns, double timeout_ms);

  static std::int64_t now_ns();

 private:
  void run();
  void record_failure(const std::string& error);

  SourceFactory make_source_;
  CameraLinkSettings settings_;
  std::unique_ptr<camera::CameraSource> source_;
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  CameraLinkStatus status_;
  std::optional<camera::CameraFrame> latest_;
  std::int64_t latest_grab_started_ns_ = 0;
  std::int64_t wanted_after_ns_ = 0;  // grab_fresh() wants a grab begun at or after this
  bool started_ = false, stopping_ = false;
  std::thread thread_;
};

}  // namespace pelletcell::devices
