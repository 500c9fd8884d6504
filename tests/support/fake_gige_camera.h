#pragma once
// A fake GigE Vision camera on loopback for tests, shared by every suite that talks GigE Vision
// (the camera's aravis driver, the scanCONTROL driver over Aravis): Aravis's own ArvGvFakeCamera
// run inside the test process. It answers the real GVCP (control, UDP 3956) and streams real
// GVSP packets from 127.0.0.1, so the driver under test goes through Aravis's network code, not
// a shortcut. Link the test with PkgConfig::ARAVIS (hal/CMakeLists.txt finds it).
//
// GVCP listens on UDP 3956 of the interface address, so there can be one fake camera per address
// on the whole machine: every FakeGigECamera holds an flock on /tmp/pelletcell-fake-gige-<addr>.lock
// for its life (the kernel releases it if the test dies). Parallel ctest runs from other build
// directories wait for it instead of colliding (within one ctest run, also give the test
// RESOURCE_LOCK fake_gige).
//
// Discovery (broadcast) is not used: tests open the camera by its address. On this machine a
// broadcast discovery answers through another interface, which is not what a test should depend on.
#include <arv.h>
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <thread>

namespace pelletcell::test {

struct FakeGigECameraOptions {
  std::string address = "127.0.0.1";  // the interface address GVCP binds and GVSP comes from
  std::string serial = "PCTEST01";      // the device id becomes "Aravis-Fake-<serial>"
  std::string genicam_xml_path;         // "": Aravis's built-in description (Mono8, Mono16, ...)
};

class FakeGigECamera {
 public:
  using Options = FakeGigECameraOptions;

  explicit FakeGigECamera(Options options = {}) : options_(std::move(options)) {
    lock_port();
    try {
      start();
    } catch (...) {
      // No destructor runs for a throwing constructor: release the machine-wide lock here, or the
      // next fake camera in this process waits for it until its timeout.
      ::close(lock_fd_);
      lock_fd_ = -1;
      throw;
    }
  }
  ~FakeGigECamera() {
    stop();
    if (lock_fd_ >= 0) ::close(lock_fd_);  // releases the flock
  }
  FakeGigECamera(const FakeGigECamera&) = delete;
  FakeGigECamera& operator=(const FakeGigECamera&) = delete;

  // (Re)start answering GVCP; throws when it does not run (port taken by something else).
  void start() {
    if (camera_ != nullptr) return;
    camera_ = options_.genicam_xml_path.empty()
                  ? arv_gv_fake_camera_new(options_.address.c_str(), options_.serial.c_str())
                  : arv_gv_fake_camera_new_full(options_.address.c_str(), options_.serial.c_str(),
                                                options_.genicam_xml_path.c_str());
    if (camera_ == nullptr || !arv_gv_fake_camera_is_running(camera_)) {
      stop();
      throw std::runtime_error("fake GigE camera: cannot serve GVCP on " + options_.address + ":3956");
    }
  }
  // The camera disappears from the network: GVCP unanswered, no more GVSP. The lock stays held.
  void stop() {
    if (camera_ != nullptr) g_object_unref(camera_);
    camera_ = nullptr;
  }
  bool running() const { return camera_ != nullptr; }
  const std::string& address() const { return options_.address; }
  // The register model behind the network face (to read what a driver wrote: pixel format...).
  ArvFakeCamera* registers() const { return camera_ ? arv_gv_fake_camera_get_fake_camera(camera_) : nullptr; }

  // Aravis's built-in GenICam description of the fake camera, to write an edited variant.
  static std::string builtin_genicam_xml() {
    ArvFakeCamera* model = arv_fake_camera_new("XMLDUMP");
    std::size_t size = 0;
    const char* xml = arv_fake_camera_get_genicam_xml(model, &size);
    std::string out = xml != nullptr ? std::string(xml, size) : std::string();
    g_object_unref(model);
    return out;
  }

 private:
  void lock_port() {
    const std::string path = "/tmp/pelletcell-fake-gige-" + options_.address + ".lock";
    lock_fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
    if (lock_fd_ < 0) throw std::runtime_error("fake GigE camera: cannot open " + path);
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(300);
    while (::flock(lock_fd_, LOCK_EX | LOCK_NB) != 0) {
      if (std::chrono::steady_clock::now() > give_up)
        throw std::runtime_error("fake GigE camera: " + path + " held for 300 s by another test");
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  }

  Options options_;
  ArvGvFakeCamera* camera_ = nullptr;
  int lock_fd_ = -1;
};

// What ArvFakeCamera's default fill pattern ("diagonal ramp", Aravis 0.8 arvfakecamera.c) puts
// at pixel (x, y) of frame frame_id in Mono8, written again here from its definition so tests
// check received pixels against an independent value: ((x + y + frame_id) mod 255) scaled by
// 1 + gain + log10(exposure_us / 10000), clamped to [0, 255] and truncated.
inline std::uint8_t fake_camera_mono8(std::uint32_t x, std::uint32_t y, std::uint64_t frame_id, double exposure_us,
                                      double gain = 0) {
  const double scale = 1.0 + gain + std::log10(exposure_us / 10000.0);
  const double value = static_cast<double>((x + y + frame_id) % 255) * scale;
  return static_cast<std::uint8_t>(std::clamp(value, 0.0, 255.0));
}
// The same in Mono16: (256 (x + y + frame_id) mod 65535) scaled, clamped to [0, 65535].
inline std::uint16_t fake_camera_mono16(std::uint32_t x, std::uint32_t y, std::uint64_t frame_id, double exposure_us,
                                        double gain = 0) {
  const double scale = 1.0 + gain + std::log10(exposure_us / 10000.0);
  const double value = static_cast<double>((256 * (x + y + frame_id)) % 65535) * scale;
  return static_cast<std::uint16_t>(std::clamp(value, 0.0, 65535.0));
}

}  // namespace pelletcell::test
