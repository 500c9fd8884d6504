#pragma once
// Where pictures come from: pelletcell-sim's camera stream ("sim"), a directory of PGM/PNG
// files ("replay") or a GigE Vision camera through Aravis ("aravis": only in a build with
// Aravis; make_camera_source says so otherwise). docs/camera.md.
//
// No thread of its own: grab() blocks the calling thread for at most its timeout, so call it
// from a slow-device thread, never from the RSI thread. Every method is thread-safe;
// deactivate() from another thread ends a grab in progress (DeviceError) within 50 ms.
#include <cstdint>
#include <memory>
#include <string>

#include "core/config/cell_config.h"
#include "hal/camera/camera_frame.h"

namespace pelletcell::camera {

enum class CameraState : std::uint8_t {
  unconfigured,
  inactive,      // configured, not activated
  connected,     // active and the link is up (replay: active)
  disconnected,  // active, no link now (cause in last_error); the next grab() connects again
};
const char* to_string(CameraState state);

struct CameraStatus {
  CameraState state = CameraState::unconfigured;
  std::uint64_t frames = 0;      // grabbed since configure()
  std::uint64_t timeouts = 0;    // grabs that ended without a frame in time
  std::uint64_t frames_bad = 0;  // frames that failed to parse (each drops the link)
  std::uint64_t connects = 0;    // successful connections
  std::string last_error;        // empty until something went wrong; stays after recovery
};

struct CameraSourceSettings {
  std::string driver = "sim";  // sim | replay | aravis
  std::string address;         // sim: the camera stream; aravis: IP address or device id
  std::uint16_t port = 0;
  std::string replay_dir;      // replay: .pgm/.png files taken in name order
  bool replay_loop = false;    // replay: start again after the last file (else DeviceError)
  double timeout_ms = 2000;    // connect, and the default grab timeout
  double exposure_us = 2000;   // replay: reported with every frame
};

// driver/address/port/replay_dir/timeout/exposure from the cell description.
CameraSourceSettings settings_from(const CameraSpec& camera);

class CameraSource {
 public:
  virtual ~CameraSource() = default;
  virtual void configure(const CameraSourceSettings&) = 0;  // ConfigError; only while inactive
  // sim: one connect attempt bounded by timeout_ms; a failure is not thrown but kept in the
  // status (state disconnected), the next grab() tries again.
  virtual void activate() = 0;
  virtual void deactivate() = 0;
  // One frame, host_receive_ns stamped when it was complete. DeviceError naming the device
  // (not active, unreachable, link closed, no frame within timeout_ms, a frame that does not
  // parse); the link is dropped after any of these and re-established by the next grab().
  virtual CameraFrame grab(double timeout_ms) = 0;
  virtual CameraStatus status() const = 0;
};

// A configured source (state inactive) for settings.driver: "sim" | "replay" | "aravis" (in a
// build without Aravis: DeviceError "built without Aravis"); anything else ConfigError.
std::unique_ptr<CameraSource> make_camera_source(const CameraSourceSettings& settings);

// "camera ADDR:PORT" / "camera replay DIR": how messages name the device.
std::string device_name(const CameraSourceSettings& settings);

}  // namespace pelletcell::camera
