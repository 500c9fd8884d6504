#include "sim_hal/cell_server/sim_args.h"

#include <charconv>
#include <cmath>

namespace pelletcell::sim {
namespace {

template <typename T>
T whole(const std::string& text, const std::string& flag, T lo, T hi) {
  T value{};
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec == std::errc::result_out_of_range) throw SimUsageError(flag + ": " + text + " is out of range");
  if (ec != std::errc() || ptr != text.data() + text.size() || text.empty()) {
    throw SimUsageError(flag + ": '" + text + "' is not a whole number");
  }
  if (value < lo || value > hi) {
    throw SimUsageError(flag + ": " + text + " is out of range [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  }
  return value;
}

double real(const std::string& text, const std::string& flag, double lo, double hi) {
  double value = 0;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || ptr != text.data() + text.size() || text.empty() || !std::isfinite(value)) {
    throw SimUsageError(flag + ": '" + text + "' is not a number");
  }
  if (value < lo || value > hi) throw SimUsageError(flag + ": " + text + " is out of range");
  return value;
}

}  // namespace

const char* sim_usage() {
  return "usage: pelletcell-sim --config cell.yaml [--pellets N --seed S | --scene scene.json]\n"
         "                      [--modbus-listen ADDR:PORT] [--faults FILE] [--fault \"SPEC\"]...\n"
         "                      [--truth FILE] [--rsi-restart-ms MS] [--scanner-listen ADDR:PORT]\n"
         "                      [--camera-listen ADDR:PORT]\n"
         "  runs the simulated cell until SIGTERM/SIGINT; prints READY rsi=.. modbus=.. scanner=.. on stdout\n"
         "  fault SPEC: 'at SECONDS FAULT [ARG]' or 'on EVENT N FAULT [ARG]' (docs/sim-cell.md)\n";
}

Endpoint parse_endpoint(const std::string& text, const std::string& flag) {
  const auto colon = text.rfind(':');
  if (colon == std::string::npos || colon == 0) throw SimUsageError(flag + ": '" + text + "' is not ADDR:PORT");
  Endpoint e;
  e.address = text.substr(0, colon);
  e.port = whole<std::uint16_t>(text.substr(colon + 1), flag + " port", 0, 65535);
  return e;
}

SimArgs parse_sim_args(const std::vector<std::string>& args) {
  SimArgs out;
  for (std::size_t i = 0; i < args.size(); ++i) {
    std::string flag = args[i];
    std::optional<std::string> inline_value;
    if (const auto eq = flag.find('='); flag.rfind("--", 0) == 0 && eq != std::string::npos) {
      inline_value = flag.substr(eq + 1);
      flag = flag.substr(0, eq);
    }
    auto value = [&]() -> std::string {
      if (inline_value) return *inline_value;
      if (i + 1 >= args.size()) throw SimUsageError(flag + " needs a value");
      return args[++i];
    };
    if (flag == "--help" || flag == "-h") {
      out.help = true;
    } else if (flag == "--config") {
      out.config_path = value();
    } else if (flag == "--pellets") {
      out.pellets = whole<int>(value(), flag, 0, 100000);
    } else if (flag == "--seed") {
      out.seed = whole<std::uint64_t>(value(), flag, 0, UINT64_MAX);
    } else if (flag == "--scene") {
      out.scene_path = value();
    } else if (flag == "--modbus-listen") {
      out.modbus_listen = parse_endpoint(value(), flag);
    } else if (flag == "--scanner-listen") {
      out.scanner_listen = parse_endpoint(value(), flag);
    } else if (flag == "--camera-listen") {
      out.camera_listen = parse_endpoint(value(), flag);
    } else if (flag == "--faults") {
      out.faults_path = value();
    } else if (flag == "--fault") {
      out.inline_faults.push_back(value());
    } else if (flag == "--truth") {
      out.truth_path = value();
    } else if (flag == "--rsi-restart-ms") {
      out.rsi_restart_ms = real(value(), flag, 0, 600000);
    } else {
      throw SimUsageError("unknown argument '" + args[i] + "'");
    }
    if (inline_value && (flag == "--help" || flag == "-h")) throw SimUsageError(flag + " takes no value");
  }
  if (out.help) return out;
  if (out.config_path.empty()) throw SimUsageError("--config is required");
  if (!out.scene_path.empty() && out.pellets) throw SimUsageError("--scene and --pellets exclude each other");
  return out;
}

}  // namespace pelletcell::sim
