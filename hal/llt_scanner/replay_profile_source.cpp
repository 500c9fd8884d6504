// The "replay" profile source: a recording file read at activate(); every start_acquisition()
// hands the whole recording over at once (no pacing), with the recorded host_receive_ns or, with
// replay_restamp, shifted so that the first profile carries the time of start_acquisition().
// Nothing here is slow, so unlike the sim source it needs no thread.
#include <mutex>

#include "core/common/error.h"
#include "hal/llt_scanner/profile_recording.h"
#include "hal/llt_scanner/profile_source_drivers.h"
#include "hal/llt_scanner/profile_stream.h"
#include "hal/llt_scanner/socket_util.h"

namespace pelletcell::scanner {
namespace {

class ReplayProfileSource final : public ProfileSource {
 public:
  void configure(const ProfileSourceSettings& settings) override {
    if (settings.driver != "replay") {
      throw ConfigError("scanner replay source: driver is '" + settings.driver + "', expected 'replay'");
    }
    if (settings.replay_path.empty()) throw ConfigError("scanner replay source: replay_path is empty");
    if (settings.max_profiles == 0) throw ConfigError("scanner replay source: max_profiles must be > 0");
    std::lock_guard lock(mutex_);
    settings_ = settings;
    status_ = ScannerStatus{};
    status_.state = ScannerState::inactive;
    recording_ = {};
    kept_.clear();
  }

  // FileFormatError (state faulted, cause in last_error) for a missing or malformed file.
  void activate() override {
    std::lock_guard lock(mutex_);
    if (status_.state == ScannerState::unconfigured) {
      throw ConfigError("scanner replay source: activate() before configure()");
    }
    try {
      recording_ = read_profile_recording(settings_.replay_path);
    } catch (const Error& e) {
      status_.state = ScannerState::faulted;
      status_.last_error = e.what();
      throw;
    }
    ++status_.connects;
    status_.state = ScannerState::connected;
  }

  void deactivate() override {
    std::lock_guard lock(mutex_);
    if (status_.state == ScannerState::unconfigured) return;
    status_.state = ScannerState::inactive;
  }

  void start_acquisition() override {
    std::lock_guard lock(mutex_);
    if (status_.state != ScannerState::connected && status_.state != ScannerState::acquiring) {
      status_.last_error = std::string("scanner replay source: start_acquisition() while ") +
                           to_string(status_.state);
      return;
    }
    status_.state = ScannerState::acquiring;
    const auto& profiles = recording_.profiles;
    const std::int64_t shift =
        settings_.replay_restamp && !profiles.empty() ? monotonic_ns() - profiles.front().host_receive_ns : 0;
    for (std::size_t i = 0; i < profiles.size(); ++i) {
      if (i > 0) status_.lost += profiles_lost_between(profiles[i - 1].stamp.counter, profiles[i].stamp.counter);
      if (kept_.size() >= settings_.max_profiles) {
        ++status_.dropped;
        status_.last_error = "scanner: profile buffer full (" + std::to_string(settings_.max_profiles) +
                             " profiles); take_profiles() was not called, newer profiles dropped";
        continue;
      }
      kept_.push_back(profiles[i]);
      kept_.back().host_receive_ns += shift;
      ++status_.profiles;
    }
  }

  void stop_acquisition() override {
    std::lock_guard lock(mutex_);
    if (status_.state == ScannerState::acquiring) status_.state = ScannerState::connected;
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
  mutable std::mutex mutex_;
  ProfileSourceSettings settings_;
  ScannerStatus status_;
  ProfileRecording recording_;
  std::vector<Profile> kept_;
};

}  // namespace

std::unique_ptr<ProfileSource> make_replay_profile_source() {
  return std::make_unique<ReplayProfileSource>();
}

}  // namespace pelletcell::scanner
