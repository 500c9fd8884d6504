#include "daemon/notify/watchdog.h"

#include <spdlog/spdlog.h>

namespace pelletcell::daemon {

Watchdog::Watchdog(const Notifier& notifier, std::chrono::microseconds timeout,
                   std::function<bool()> healthy)
    : notifier_(notifier), interval_(timeout / 2), healthy_(std::move(healthy)) {}

Watchdog::~Watchdog() { stop(); }

void Watchdog::start() {
  if (thread_.joinable()) return;
  {
    const std::lock_guard lock(mutex_);
    stop_ = false;
  }
  thread_ = std::thread([this] { loop(); });
}

void Watchdog::stop() {
  {
    const std::lock_guard lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void Watchdog::loop() {
  bool was_healthy = true;
  std::unique_lock lock(mutex_);
  while (!stop_) {
    lock.unlock();
    const bool healthy = healthy_();
    if (healthy) {
      if (notifier_.send("WATCHDOG=1")) ++pings_;
      if (!was_healthy) spdlog::warn("watchdog: controller alive again, pings resumed");
    } else {
      ++missed_;
      if (was_healthy) spdlog::error("watchdog: controller not alive, withholding WATCHDOG=1");
    }
    was_healthy = healthy;
    lock.lock();
    wake_.wait_for(lock, interval_, [this] { return stop_; });
  }
}

}  // namespace pelletcell::daemon
