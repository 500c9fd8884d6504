// pelletcelld --config FILE [--state-dir DIR] [--socket PATH] [--run-dir DIR] [--log-level L]
// The long-running cell controller (docs/daemon.md). Threads: the controller thread runs
// CellController::run(); the operator thread serves the socket; the watchdog thread pings
// systemd while the controller is alive; the main thread waits for SIGTERM/SIGINT or for the
// controller to end (the socket's `shutdown`). Exit 0 on a clean shutdown, 1 on a failure,
// 2 on bad arguments, 3 on a bad config.
#include <grp.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <spdlog/spdlog.h>

#include "core/cell/cell_controller.h"
#include "core/common/error.h"
#include "core/config/config_loader.h"
#include "core/geometry/kuka.h"
#include "daemon/fake_devices/fake_cell_devices.h"
#include "daemon/logging/logging.h"
#include "daemon/notify/sd_notify.h"
#include "daemon/notify/watched_devices.h"
#include "daemon/notify/watchdog.h"
#include "daemon/operator/cell_backend.h"
#include "daemon/operator/cell_events.h"
#include "daemon/operator/listen_socket.h"
#include "daemon/operator/operator_server.h"
#include "daemon/operator/peer_policy.h"
#include "daemon/state/file_journal_store.h"
#ifdef PELLETCELL_REAL_DEVICES
#include "daemon/devices/camera_link.h"
#include "daemon/devices/real_cell_devices.h"
#include "daemon/operator/devices_json.h"
#endif
#ifdef PELLETCELL_RUN_ARTIFACTS
#include "daemon/artifacts/artifact_observer.h"
#endif

namespace pelletcell::daemon {
namespace {

constexpr int kExitOk = 0, kExitFailure = 1, kExitUsage = 2, kExitBadConfig = 3;

constexpr const char* kUsage =
    "usage: pelletcelld --config FILE [--state-dir DIR] [--socket PATH] [--run-dir DIR]\n"
    "                   [--log-level trace|debug|info|warn|error|critical|off]\n";

struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct Options {
  std::string config_path;
  std::optional<std::string> state_dir, socket_path, run_dir, log_level;
  // Hidden, for process tests: "fake" runs without a cell (daemon/fake_devices).
  std::string devices = "real";
  bool fake_hang_in_scan = false;
  double hang_limit_s = 120;  // a device call this long means the controller is stuck
  bool realtime = true;
};

Options parse_options(int argc, char** argv) {
  static const std::map<std::string, std::string Options::*> kText = {{"--config", &Options::config_path},
                                                                      {"--devices", &Options::devices}};
  static const std::map<std::string, std::optional<std::string> Options::*> kOptional = {
      {"--state-dir", &Options::state_dir}, {"--socket", &Options::socket_path},
      {"--run-dir", &Options::run_dir},     {"--log-level", &Options::log_level}};
  Options options;
  for (int i = 1; i < argc; ++i) {
    std::string flag = argv[i];
    std::optional<std::string> value;
    if (const auto eq = flag.find('='); eq != std::string::npos && flag.rfind("--", 0) == 0) {
      value = flag.substr(eq + 1);
      flag = flag.substr(0, eq);
    }
    if (flag == "--fake-hang-in-scan" || flag == "--no-realtime") {
      if (value) throw UsageError(flag + " takes no value");
      if (flag == "--no-realtime") options.realtime = false;
      if (flag == "--fake-hang-in-scan") options.fake_hang_in_scan = true;
      continue;
    }
    const bool known = kText.count(flag) || kOptional.count(flag) || flag == "--hang-limit-s";
    if (!known) throw UsageError("unknown argument '" + flag + "'");
    if (!value) {
      if (i + 1 >= argc) throw UsageError(flag + " needs a value");
      value = argv[++i];
    }
    if (flag == "--hang-limit-s") {
      char* end = nullptr;
      options.hang_limit_s = std::strtod(value->c_str(), &end);
      if (end == value->c_str() || *end != '\0' || !(options.hang_limit_s > 0)) {
        throw UsageError("--hang-limit-s needs a number of seconds > 0");
      }
    } else if (kText.count(flag)) {
      options.*kText.at(flag) = *value;
    } else {
      options.*kOptional.at(flag) = *value;
    }
  }
  if (options.config_path.empty()) throw UsageError("--config FILE is required");
  if (options.devices != "real" && options.devices != "fake") throw UsageError("--devices is real or fake");
  if (options.log_level && !is_log_level(*options.log_level)) {
    throw UsageError("unknown log level '" + *options.log_level + "'");
  }
  return options;
}

// systemd passes directories as colon-separated lists; the first one is ours.
std::optional<std::string> directory_from_environment(const char* name) {
  const char* value = std::getenv(name);
  if (value == nullptr || *value == '\0') return std::nullopt;
  const std::string text = value;
  return text.substr(0, text.find(':'));
}

// Flags override the systemd directories, which override the config.
void apply_overrides(const Options& options, DaemonSpec& spec) {
  if (const auto dir = directory_from_environment("STATE_DIRECTORY")) spec.state_dir = *dir;
  if (const auto dir = directory_from_environment("RUNTIME_DIRECTORY")) spec.socket_path = *dir + "/pelletcelld.sock";
  if (options.state_dir) spec.state_dir = *options.state_dir;
  if (options.socket_path) spec.socket_path = *options.socket_path;
  if (options.log_level) spec.log_level = *options.log_level;
}

// The socket's group: the configured one when it exists; else ours (only our user and root
// may connect then), with a warning, so a development machine without the group still runs.
std::optional<gid_t> socket_group(const std::string& name) {
  if (name.empty()) return getegid();
  if (const auto gid = group_id(name)) return gid;
  spdlog::warn("socket group '{}' does not exist; using the daemon's own group", name);
  return getegid();
}

struct Devices {
  std::unique_ptr<cell::CellDevices> owned;
  std::function<std::string()> status_json;
};

Devices make_devices(const Options& options, const CellConfig& config) {
  Devices d;
  if (options.devices == "fake") {
    const Eigen::Isometry3d T_base_tcp = to_isometry(config.robot.home) * to_isometry(config.gripper.T_flange_tcp);
    auto fake = std::make_unique<FakeCellDevices>(T_base_tcp, FakeDevicesOptions{5, options.fake_hang_in_scan});
    FakeCellDevices* raw = fake.get();
    d.status_json = [raw] {
      return "{\"kind\":\"fake\",\"moves\":" + std::to_string(raw->moves()) +
             ",\"scans\":" + std::to_string(raw->scans()) + "}";
    };
    d.owned = std::move(fake);
    spdlog::warn("running with FAKE devices: no robot, no gripper, no scanner");
    return d;
  }
#ifdef PELLETCELL_REAL_DEVICES
  devices::DevicesOptions device_options;
  device_options.realtime = options.realtime;
  auto real = devices::make_cell_devices(config, device_options);
  devices::RealCellDevices* raw = real.get();
  d.status_json = [raw] { return devices_status_json(raw->status()); };
  d.owned = std::move(real);
  return d;
#else
  throw ConfigError("this pelletcelld was built without daemon/devices; only --devices fake works");
#endif
}

// Blocks SIGTERM/SIGINT/SIGHUP in every thread; the main thread takes them with sigtimedwait.
sigset_t block_termination_signals() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGTERM);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGHUP);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  signal(SIGPIPE, SIG_IGN);
  return set;
}

int serve(const Options& options, const CellConfig& config, const Notifier& notifier, const sigset_t& signals) {
  // Before the journal is opened (it may repair a torn tail) or a device port is bound.
  refuse_if_live(config.daemon.socket_path);
  state::FileJournalStore store(config.daemon.state_dir);
  for (const auto& warning : store.warnings()) spdlog::warn("journal: {}", warning);
  spdlog::info("state directory {}", config.daemon.state_dir);

  Devices devices = make_devices(options, config);
  WatchedDevices watched(*devices.owned);

#ifdef PELLETCELL_REAL_DEVICES
  // Optional and on its own thread: a camera that is off or down is a state in `status`, not a
  // fault; the controller never calls it.
  devices::CameraLink camera_link;
  camera_link.start(devices::camera_link_settings_from(config.camera));
  devices.status_json = [inner = devices.status_json, &camera_link] {
    return with_camera_json(inner(), camera_link.status());
  };
#endif

  std::unique_ptr<cell::CellObserver> artifacts;
  if (options.run_dir) {
#ifdef PELLETCELL_RUN_ARTIFACTS
    artifacts::RunArtifacts::CameraShot camera_shot;
#ifdef PELLETCELL_REAL_DEVICES
    if (config.camera.enabled) {
      camera_shot = [&camera_link, timeout_ms = 2 * config.camera.timeout_ms](std::int64_t after_ns) {
        return camera_link.grab_fresh(after_ns, timeout_ms);
      };
    }
#endif
    artifacts = std::make_unique<artifacts::RunArtifacts>(*options.run_dir, config.bin, std::move(camera_shot));
    spdlog::info("run artifacts in {}", *options.run_dir);
#else
    spdlog::warn("--run-dir {}: this build has no daemon/artifacts; nothing is written there", *options.run_dir);
#endif
  }

  // The server exists before the controller can emit; events published earlier are dropped.
  OperatorServer* server_for_events = nullptr;
  CellEvents events([&server_for_events](const std::string& json) {
    if (server_for_events != nullptr) server_for_events->publish_event(json);
  }, notifier, artifacts.get());
  cell::CellController controller(config, watched, store, events);
  CellBackend backend(controller, events, [&watched] { return watched.now_ns(); }, devices.status_json);
  OperatorServer server(backend, OperatorServerSettings{config.daemon.socket_path,
                                                        socket_group(config.daemon.socket_group)});
  server.start();
  server_for_events = &server;

  std::atomic<bool> controller_running{true};
  std::string controller_failure;
  std::thread controller_thread([&] {
    try {
      controller.run();
    } catch (const std::exception& e) {
      controller_failure = e.what();
    }
    controller_running = false;
  });

  std::unique_ptr<Watchdog> watchdog;
  if (const auto timeout = watchdog_timeout_from_environment()) {
    watchdog = std::make_unique<Watchdog>(notifier, *timeout, [&] {
      if (!controller_running) return false;
      (void)controller.status();  // blocks if the controller holds its lock forever: no ping
      const auto busy = watched.busy_for_s();
      return !(busy && *busy > options.hang_limit_s);
    });
    watchdog->start();
    spdlog::info("watchdog: pinging every {} ms", watchdog->ping_interval().count() / 1000);
  }
  notifier.send("READY=1\n" + status_message(std::string("idle: ready, socket ") + config.daemon.socket_path));
  spdlog::info("pelletcelld ready (pid {})", getpid());

  bool stopping = false;
  auto stop_deadline = std::chrono::steady_clock::time_point::max();
  const timespec tick{0, 200'000'000};
  while (controller_running) {
    siginfo_t info{};
    const int sig = sigtimedwait(&signals, &info, &tick);
    if (sig > 0 && !stopping) {
      spdlog::info("signal {}: shutting down", sig);
      stopping = true;
      notifier.send("STOPPING=1");
      const std::string why = controller.command("shutdown");
      if (!why.empty()) spdlog::warn("shutdown: {}", why);
      stop_deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    }
    if (std::chrono::steady_clock::now() > stop_deadline) {
      spdlog::critical("the controller did not stop within 20 s; exiting without it");
      notifier.send("STOPPING=1");
      server.stop();
      std::_Exit(kExitFailure);
    }
  }
  controller_thread.join();
  if (!stopping) notifier.send("STOPPING=1");
  if (watchdog) watchdog->stop();
  server.stop();
  artifacts.reset();  // writes the scans still queued
  if (!controller_failure.empty()) {
    spdlog::critical("controller failed: {}", controller_failure);
    return kExitFailure;
  }
  spdlog::info("pelletcelld stopped");
  return kExitOk;
}

}  // namespace
}  // namespace pelletcell::daemon

int main(int argc, char** argv) {
  using namespace pelletcell;
  using namespace pelletcell::daemon;
  Options options;
  try {
    options = parse_options(argc, argv);
  } catch (const UsageError& e) {
    std::cerr << "pelletcelld: " << e.what() << "\n" << kUsage;
    return kExitUsage;
  }
  const sigset_t signals = block_termination_signals();
  const Notifier notifier = Notifier::from_environment();
  CellConfig config;
  try {
    config = load_cell_config(options.config_path);
    apply_overrides(options, config.daemon);
    setup_logging(config.daemon.log_level, stderr_is_journal());
  } catch (const Error& e) {
    std::cerr << "pelletcelld: " << e.what() << "\n";
    return kExitBadConfig;
  }
  try {
    return serve(options, config, notifier, signals);
  } catch (const ConfigError& e) {
    spdlog::critical("{}", e.what());
    notifier.send(status_message(std::string("failed: ") + e.what()));
    return kExitBadConfig;
  } catch (const std::exception& e) {
    spdlog::critical("{}", e.what());
    notifier.send(status_message(std::string("failed: ") + e.what()));
    return kExitFailure;
  }
}
