// pelletctl scan-record --out FILE [--scanner ADDR:PORT] [--config cell.yaml] [--seconds S]
//                       [--profiles N] [--mode full|partial_xz] [--json]
// pelletctl scan-record --inspect FILE [--json]
// Records profiles from a profile stream (pelletcell-sim) into a recording file for the replay
// source, or summarises an existing recording. Prints profiles, lost, bad frames, duration and the
// rate seen in the receive stamps. No link or no profiles: exit 1; a bad file: exit 3.
#include <chrono>
#include <cstdio>
#include <iostream>
#include <sstream>
#include <thread>

#include "core/common/error.h"
#include "core/config/config_loader.h"
#include "hal/llt_scanner/profile_recording.h"
#include "hal/llt_scanner/profile_source.h"
#include "hal/llt_scanner/profile_stream.h"
#include "tools/pelletctl/args.h"
#include "tools/pelletctl/command.h"

namespace pelletcell::cli {
namespace {

struct Summary {
  std::size_t profiles = 0;
  std::uint64_t lost = 0, frames_bad = 0, dropped = 0, sequence_gaps = 0;
  double span_s = 0;
  ProfileTransferMode mode = ProfileTransferMode::partial_xz;
};

Summary summarise(const std::vector<Profile>& profiles, ProfileTransferMode mode) {
  Summary summary;
  summary.profiles = profiles.size();
  summary.mode = mode;
  for (std::size_t i = 1; i < profiles.size(); ++i) {
    summary.lost += scanner::profiles_lost_between(profiles[i - 1].stamp.counter, profiles[i].stamp.counter);
  }
  if (profiles.size() > 1) {
    summary.span_s = static_cast<double>(profiles.back().host_receive_ns - profiles.front().host_receive_ns) * 1e-9;
  }
  return summary;
}

void print(const Summary& s, const std::string& path, bool json) {
  const double rate = s.span_s > 0 ? static_cast<double>(s.profiles - 1) / s.span_s : 0;
  char line[512];
  if (json) {
    std::snprintf(line, sizeof line,
                  "{\"path\":\"%s\",\"mode\":\"%s\",\"profiles\":%zu,\"lost\":%llu,\"frames_bad\":%llu,"
                  "\"dropped\":%llu,\"sequence_gaps\":%llu,\"span_s\":%.3f,\"rate_hz\":%.1f}\n",
                  path.c_str(), scanner::to_string(s.mode), s.profiles, static_cast<unsigned long long>(s.lost),
                  static_cast<unsigned long long>(s.frames_bad), static_cast<unsigned long long>(s.dropped),
                  static_cast<unsigned long long>(s.sequence_gaps), s.span_s, rate);
  } else {
    std::snprintf(line, sizeof line,
                  "%s: %zu profiles (%s), lost %llu, bad frames %llu, dropped %llu, server skipped %llu, %.3f s, %.1f Hz\n",
                  path.c_str(), s.profiles, scanner::to_string(s.mode), static_cast<unsigned long long>(s.lost),
                  static_cast<unsigned long long>(s.frames_bad), static_cast<unsigned long long>(s.dropped),
                  static_cast<unsigned long long>(s.sequence_gaps), s.span_s, rate);
  }
  std::cout << line;
}

void apply_endpoint(const std::string& endpoint, scanner::ProfileSourceSettings& settings) {
  const auto colon = endpoint.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == endpoint.size()) {
    throw UsageError("--scanner: expected ADDR:PORT, got '" + endpoint + "'");
  }
  const long port = parse_int(endpoint.substr(colon + 1), "--scanner port");
  if (port < 1 || port > 65535) throw UsageError("--scanner: port " + std::to_string(port) + " is not in [1, 65535]");
  settings.address = endpoint.substr(0, colon);
  settings.port = static_cast<std::uint16_t>(port);
}

int record(const Args& args) {
  const std::string out = args.require("--out");
  const double seconds = args.get_positive("--seconds", 2.0, "number of seconds");
  const long max_profiles = args.get_int("--profiles", 0);
  if (max_profiles < 0) throw UsageError("--profiles must be >= 0");
  ProfileTransferMode mode = ProfileTransferMode::partial_xz;
  if (const auto name = args.get("--mode")) {
    try {
      mode = scanner::transfer_mode_from_name(*name);
    } catch (const ConfigError& e) {
      throw UsageError(std::string("--mode: ") + e.what());
    }
  }
  const CellConfig config = load_cell_config(args.get("--config").value_or(default_config_path()));
  scanner::ProfileSourceSettings settings = scanner::settings_from(config.scanner);
  settings.driver = "sim";
  if (const auto endpoint = args.get("--scanner")) apply_endpoint(*endpoint, settings);
  auto source = scanner::make_profile_source(settings);
  source->activate();
  if (!scanner::wait_for_state(*source, scanner::ScannerState::connected, settings.timeout_ms + 200)) {
    std::cerr << "pelletctl scan-record: no connection to " << settings.address << ":" << settings.port << ": "
              << source->status().last_error << "\n";
    return kExitFailure;
  }
  source->start_acquisition();
  std::vector<Profile> profiles;
  const auto t0 = std::chrono::steady_clock::now();
  while (ms_since(t0) < seconds * 1000 &&
         (max_profiles == 0 || profiles.size() < static_cast<std::size_t>(max_profiles))) {
    for (auto& profile : source->take_profiles()) profiles.push_back(std::move(profile));
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  source->stop_acquisition();
  for (auto& profile : source->take_profiles()) profiles.push_back(std::move(profile));
  if (max_profiles > 0 && profiles.size() > static_cast<std::size_t>(max_profiles)) {
    profiles.resize(static_cast<std::size_t>(max_profiles));
  }
  const scanner::ScannerStatus status = source->status();
  source->deactivate();
  if (profiles.empty()) {
    std::cerr << "pelletctl scan-record: no profiles in " << seconds << " s (scanner "
              << scanner::to_string(status.state) << (status.last_error.empty() ? "" : ": ") << status.last_error
              << ")\n";
    return kExitFailure;
  }
  scanner::write_profile_recording(out, profiles, mode);
  Summary summary = summarise(profiles, mode);
  summary.frames_bad = status.frames_bad;
  summary.dropped = status.dropped;
  summary.sequence_gaps = status.sequence_gaps;
  print(summary, out, args.has("--json"));
  return kExitOk;
}

int run(std::span<const std::string> raw) {
  const Args args(raw, {"--out", "--scanner", "--config", "--seconds", "--profiles", "--mode", "--inspect"},
                  {"--json"});
  if (!args.positional().empty()) throw UsageError("unexpected argument '" + args.positional().front() + "'");
  if (const auto path = args.get("--inspect")) {
    if (args.has("--out")) throw UsageError("--inspect and --out exclude each other");
    const scanner::ProfileRecording recording = scanner::read_profile_recording(*path);
    print(summarise(recording.profiles, recording.mode), *path, args.has("--json"));
    return kExitOk;
  }
  if (!args.has("--out")) throw UsageError("expected --out FILE (record) or --inspect FILE");
  return record(args);
}

const CommandRegistration registration{
    "scan-record", "record laser profiles from a profile stream into a replay file (or --inspect one)", &run};

}  // namespace
}  // namespace pelletcell::cli
