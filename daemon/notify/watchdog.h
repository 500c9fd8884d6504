#pragma once
// Sends WATCHDOG=1 every half timeout, but only while healthy() says the controller is alive:
// a hung controller stops the pings and systemd restarts the daemon.
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <thread>

#include "daemon/notify/sd_notify.h"

namespace pelletcell::daemon {

class Watchdog {
 public:
  // healthy() is called from the watchdog thread before each ping; it may block (a blocked
  // check means no ping, which is what a hang should cause).
  Watchdog(const Notifier& notifier, std::chrono::microseconds timeout, std::function<bool()> healthy);
  ~Watchdog();
  Watchdog(const Watchdog&) = delete;
  Watchdog& operator=(const Watchdog&) = delete;

  void start();
  void stop();
  std::chrono::microseconds ping_interval() const { return interval_; }
  std::uint64_t pings() const { return pings_.load(); }
  std::uint64_t missed() const { return missed_.load(); }

 private:
  void loop();

  const Notifier& notifier_;
  std::chrono::microseconds interval_;
  std::function<bool()> healthy_;
  std::mutex mutex_;
  std::condition_variable wake_;
  bool stop_ = false;
  std::thread thread_;
  std::atomic<std::uint64_t> pings_{0}, missed_{0};
};

}  // namespace pelletcell::daemon
