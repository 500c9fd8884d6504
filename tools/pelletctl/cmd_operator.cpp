// pelletctl status|start|pause|resume|stop|home|scan|reset|tubes|stats|events|shutdown
//           [--socket PATH] [--json]       and   pelletctl log-level LEVEL [--socket PATH] [--json]
// Talks to pelletcelld over its operator socket (docs/daemon.md). Human output by default;
// --json prints the reply's result (events: each event) as one JSON object per line. Exit 1 with
// the cause when the daemon is not running or refuses; `events` follows until SIGINT.
#include <csignal>
#include <cstdlib>
#include <iostream>

#include "core/common/error.h"
#include "daemon/operator/operator_client.h"
#include "tools/pelletctl/args.h"
#include "tools/pelletctl/command.h"
#include "tools/pelletctl/operator_format.h"

namespace pelletcell::cli {
namespace {

// The daemon's default (DaemonSpec::socket_path); PELLETCELL_SOCKET overrides it for a shell.
std::string socket_path(const Args& args) {
  if (const auto flag = args.get("--socket")) return *flag;
  if (const char* env = std::getenv("PELLETCELL_SOCKET"); env != nullptr && *env != '\0') return env;
  return "/run/pelletcell/pelletcelld.sock";
}

int print_reply(std::string_view cmd, const daemon::Reply& reply, bool json) {
  if (!reply.ok) {
    std::cerr << "pelletctl " << cmd << ": " << reply.error << "\n";
    return kExitFailure;
  }
  std::cout << (json ? reply.result_json + "\n" : format_result(cmd, reply.result_json)) << std::flush;
  return kExitOk;
}

volatile std::sig_atomic_t interrupted = 0;
void on_sigint(int) { interrupted = 1; }

int follow_events(daemon::OperatorClient& client, bool json) {
  // No SA_RESTART: SIGINT interrupts the wait for the next line, and we exit 0.
  struct sigaction action {};
  action.sa_handler = on_sigint;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
  const auto subscribed = client.call("events");
  if (!subscribed.ok) return print_reply("events", subscribed, json);
  while (!interrupted) {
    const auto message = client.next(1000);
    if (!message || !message->is_event) continue;
    std::cout << (json ? message->result_json + "\n" : format_event(message->result_json)) << std::flush;
  }
  return kExitOk;
}

int run_operator(std::string_view cmd, std::span<const std::string> raw) {
  const Args args(raw, {"--socket"}, {"--json"});
  std::string level;
  if (cmd == "log_level") {
    if (args.positional().size() != 1) throw UsageError("log-level needs one LEVEL (trace debug info warn error critical off)");
    level = args.positional()[0];
  } else if (!args.positional().empty()) {
    throw UsageError("unexpected argument '" + args.positional()[0] + "'");
  }
  const bool json = args.has("--json");
  try {
    daemon::OperatorClient client(socket_path(args));
    if (cmd == "events") return follow_events(client, json);
    return print_reply(cmd, client.call(cmd, level), json);
  } catch (const DeviceError& e) {
    std::cerr << "pelletctl " << cmd << ": " << e.what() << "\n";
    return kExitFailure;
  } catch (const ProtocolError& e) {
    std::cerr << "pelletctl " << cmd << ": " << e.what() << "\n";
    return kExitFailure;
  }
}

template <const char* Name>
int run(std::span<const std::string> args) {
  return run_operator(Name, args);
}

constexpr char kStatus[] = "status", kStart[] = "start", kPause[] = "pause", kResume[] = "resume",
               kStop[] = "stop", kHome[] = "home", kScan[] = "scan", kReset[] = "reset",
               kTubes[] = "tubes", kStats[] = "stats", kEvents[] = "events",
               kShutdown[] = "shutdown", kLogLevel[] = "log_level";

const CommandRegistration registrations[] = {
    {"status", "daemon: state, cause, counts, tubes, devices", &run<kStatus>},
    {"start", "daemon: empty the bin (scan, pick, insert until bin_empty)", &run<kStart>},
    {"pause", "daemon: hold at the next step boundary", &run<kPause>},
    {"resume", "daemon: continue after pause", &run<kResume>},
    {"stop", "daemon: decelerate and go idle safely", &run<kStop>},
    {"home", "daemon: move to the home pose", &run<kHome>},
    {"scan", "daemon: scan the bin once (or retry when nothing is pickable)", &run<kScan>},
    {"reset", "daemon: leave faulted after the cause is fixed", &run<kReset>},
    {"tubes", "daemon: tube fill, capacity and marks", &run<kTubes>},
    {"stats", "daemon: counters and figures of the run", &run<kStats>},
    {"events", "daemon: follow state changes, picks and inserts until Ctrl-C", &run<kEvents>},
    {"shutdown", "daemon: stop the cell and exit the daemon", &run<kShutdown>},
    {"log-level", "daemon: set the log level (trace debug info warn error critical off)", &run<kLogLevel>},
};

}  // namespace
}  // namespace pelletcell::cli
