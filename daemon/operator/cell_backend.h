#pragma once
// The operator socket served by the real cell controller: commands go to CellController, the
// queries are built from its status, its tube inventory and the run figures of CellEvents.
#include <cstdint>
#include <functional>
#include <string>

#include "core/cell/cell_controller.h"
#include "daemon/operator/cell_events.h"
#include "daemon/operator/operator_backend.h"

namespace pelletcell::daemon {

class CellBackend final : public OperatorBackend {
 public:
  // now_ns: the devices' clock (CellStatus::since_ns is on it). devices_json: a JSON object
  // describing the devices for `status`, or empty.
  CellBackend(cell::CellController& controller, const CellEvents& events,
              std::function<std::int64_t()> now_ns, std::function<std::string()> devices_json = {});

  std::string command(std::string_view name) override;
  std::string status_json() override;
  std::string stats_json() override;
  std::string tubes_json() override;
  std::string set_log_level(std::string_view level) override;

 private:
  cell::CellController& controller_;
  const CellEvents& events_;
  std::function<std::int64_t()> now_ns_;
  std::function<std::string()> devices_json_;
};

}  // namespace pelletcell::daemon
