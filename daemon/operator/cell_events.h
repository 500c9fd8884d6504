#pragma once
// The daemon's CellObserver: every controller event becomes a log line, a line on the socket's
// `events` stream and, for state changes, a systemd STATUS=; the run directory's artifacts
// observer (when --run-dir is given) gets every event and scan too. It also keeps the timing
// figures that `stats` reports. Called on the controller thread: it never calls the controller.
#include <cstdint>
#include <functional>
#include <mutex>
#include <string>

#include "core/cell/cell_controller.h"
#include "daemon/notify/sd_notify.h"

namespace pelletcell::daemon {

struct RunFigures {
  std::int64_t first_active_ns = 0;  // the first state change out of idle
  std::int64_t last_insert_ns = 0;
  int inserts = 0;
  std::string last_state = "idle";
};

class CellEvents final : public cell::CellObserver {
 public:
  using Publish = std::function<void(const std::string& event_json)>;
  CellEvents(Publish publish, const Notifier& notifier, cell::CellObserver* artifacts = nullptr);

  void on_event(const cell::CellEvent& event) override;
  void on_scan(int scan_index, const cell::ScanData& scan, const std::vector<Detection>& detections,
               const PickPlan& plan) override;
  RunFigures figures() const;

 private:
  Publish publish_;
  const Notifier& notifier_;
  cell::CellObserver* artifacts_;
  mutable std::mutex mutex_;
  RunFigures figures_;
};

}  // namespace pelletcell::daemon
