#pragma once
// What the operator socket serves, as seen from the socket. The daemon implements it over the
// cell controller; tests implement it with a fake. Called from the operator thread only.
#include <string>
#include <string_view>

namespace pelletcell::daemon {

class OperatorBackend {
 public:
  virtual ~OperatorBackend() = default;
  // A cell command (start pause resume stop home scan reset shutdown). Returns "" when accepted,
  // else why not (the controller names its state).
  virtual std::string command(std::string_view name) = 0;
  // Each returns one JSON object (text).
  virtual std::string status_json() = 0;
  virtual std::string stats_json() = 0;
  virtual std::string tubes_json() = 0;
  // Returns "" when the level was set, else why not.
  virtual std::string set_log_level(std::string_view level) = 0;
};

}  // namespace pelletcell::daemon
