// The "replay" camera source: the .pgm/.png files of a directory in name order, one per grab.
// The file list is taken at configure(); a file that does not decode is a FileFormatError
// naming it (bad input, not a device fault); after the last file a DeviceError, or the first
// file again with replay_loop.
#include <mutex>

#include "core/common/error.h"
#include "hal/camera/camera_source_drivers.h"
#include "hal/camera/image_files.h"
#include "hal/llt_scanner/socket_util.h"

namespace pelletcell::camera {
namespace {

class ReplayCameraSource final : public CameraSource {
 public:
  void configure(const CameraSourceSettings& settings) override {
    std::lock_guard lock(mutex_);
    if (settings.driver != "replay") throw ConfigError("camera replay source: driver is '" + settings.driver + "'");
    if (status_.state == CameraState::connected) throw ConfigError("camera replay source: configure() while active");
    if (settings.replay_dir.empty()) throw ConfigError("camera replay source: camera.replay_dir is empty");
    if (!(settings.exposure_us > 0)) throw ConfigError("camera replay source: exposure_us must be > 0");
    try {
      files_ = list_image_files(settings.replay_dir);
    } catch (const FileFormatError& e) {
      throw ConfigError(std::string("camera replay source: ") + e.what());
    }
    if (files_.empty()) throw ConfigError("camera replay source: no .pgm or .png files in " + settings.replay_dir);
    settings_ = settings;
    next_ = 0;
    status_ = CameraStatus{};
    status_.state = CameraState::inactive;
  }

  void activate() override {
    std::lock_guard lock(mutex_);
    if (status_.state == CameraState::unconfigured) throw ConfigError("camera replay source: activate() before configure()");
    if (status_.state == CameraState::inactive) ++status_.connects;
    status_.state = CameraState::connected;
  }

  void deactivate() override {
    std::lock_guard lock(mutex_);
    if (status_.state == CameraState::connected) status_.state = CameraState::inactive;
  }

  CameraFrame grab(double /*timeout_ms: files are at hand*/) override {
    std::lock_guard lock(mutex_);
    const std::string name = device_name(settings_);
    if (status_.state != CameraState::connected) throw DeviceError(name + ": grab() while not active");
    if (next_ >= files_.size()) {
      if (!settings_.replay_loop) {
        status_.last_error = name + ": no more frames (" + std::to_string(files_.size()) + " replayed)";
        throw DeviceError(status_.last_error);
      }
      next_ = 0;
    }
    CameraFrame frame = read_image_file(files_[next_++]);
    frame.counter = ++status_.frames;
    frame.exposure_us = settings_.exposure_us;
    frame.host_receive_ns = scanner::monotonic_ns();
    return frame;
  }

  CameraStatus status() const override {
    std::lock_guard lock(mutex_);
    return status_;
  }

 private:
  mutable std::mutex mutex_;
  CameraSourceSettings settings_;
  std::vector<std::string> files_;
  std::size_t next_ = 0;
  CameraStatus status_;
};

}  // namespace

std::unique_ptr<CameraSource> make_replay_camera_source() { return std::make_unique<ReplayCameraSource>(); }

}  // namespace pelletcell::camera
