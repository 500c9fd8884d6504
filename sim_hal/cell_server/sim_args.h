#pragma once
// The command line of pelletcell-sim (docs/sim-cell.md), parsed by a pure function:
//   pelletcell-sim --config cell.yaml [--pellets N --seed S | --scene scene.json]
//                  [--modbus-listen ADDR:PORT] [--faults FILE] [--fault "SPEC"]...
//                  [--truth FILE] [--rsi-restart-ms MS] [--scanner-listen ADDR:PORT]
//                  [--camera-listen ADDR:PORT]
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace pelletcell::sim {

class SimUsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Endpoint {
  std::string address;
  std::uint16_t port = 0;  // 0: ephemeral
};

struct SimArgs {
  bool help = false;
  std::string config_path;
  std::optional<int> pellets;            // default 30 when no --scene
  std::optional<std::uint64_t> seed;     // default 1 (with --scene: the scene's seed)
  std::string scene_path;
  std::optional<Endpoint> modbus_listen;
  std::optional<Endpoint> scanner_listen;  // addition: overrides scanner.address/port (0: ephemeral)
  std::optional<Endpoint> camera_listen;   // addition: serves the camera there (even if camera.enabled is false)
  std::string faults_path;
  std::vector<std::string> inline_faults;  // --fault, in order
  std::string truth_path;
  double rsi_restart_ms = 500;
};

inline constexpr int kDefaultPellets = 30;

// Throws SimUsageError naming the flag. args excludes argv[0].
SimArgs parse_sim_args(const std::vector<std::string>& args);
// "ADDR:PORT" (PORT 0..65535). Throws SimUsageError.
Endpoint parse_endpoint(const std::string& text, const std::string& flag);

const char* sim_usage();

}  // namespace pelletcell::sim
