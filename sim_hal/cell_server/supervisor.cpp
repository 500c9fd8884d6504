// SimCellServer's supervisor thread: the robot's KRL loop program (a new RSI session
// rsi_restart_ms after each one ends, its IPOC continuing from the time), the Modbus server's
// scripted outages and its clients, and the truth file every truth_interval_ms.
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>

#include "core/common/error.h"
#include "sim_hal/cell_server/cell_server_impl.h"

namespace pelletcell::sim {
namespace {

using server_detail::monotonic_ns;
using server_detail::ms_to_ns;

// temp file in the same directory, then rename: a reader never sees half a file.
bool write_atomically(const std::string& path, const std::string& text) {
  const std::string temp = path + ".tmp";
  {
    std::ofstream out(temp, std::ios::trunc);
    if (!out) return false;
    out << text << '\n';
    out.flush();
    if (!out) return false;
  }
  std::error_code ec;
  std::filesystem::rename(temp, path, ec);
  return !ec;
}

}  // namespace

// IPOC counts milliseconds on the controller, so a new session continues from the time now; but
// at least one RSI timeout after the last session's end, because that forward jump (while the link
// is lost) is how the daemon's RsiDriver tells a new session from a silent old one.
std::uint64_t SimCellServer::Impl::next_first_ipoc(std::uint64_t last_first_ipoc, std::int64_t session_started_ns,
                                                   std::int64_t session_ended_ns) const {
  const std::int64_t cycle = settings.config.robot.cycle_ms;
  const std::int64_t elapsed_ms = (monotonic_ns() - t0_ns) / 1'000'000;
  const std::int64_t by_time = elapsed_ms / cycle * cycle;
  const std::int64_t last_ipoc_offset =
      static_cast<std::int64_t>(last_first_ipoc - SimRobotConfig{}.first_ipoc) +
      (session_ended_ns - session_started_ns) / 1'000'000;
  const std::int64_t after_timeout = last_ipoc_offset + (settings.config.robot.rsi_timeout_cycles + 2) * cycle;
  return SimRobotConfig{}.first_ipoc + static_cast<std::uint64_t>(std::max(by_time, after_timeout) / cycle * cycle);
}

void SimCellServer::Impl::supervisor_loop() {
  bool robot_running = true;
  std::int64_t robot_stopped_ns = 0;
  std::int64_t robot_started_ns = t0_ns;
  std::uint64_t session_first_ipoc = SimRobotConfig{}.first_ipoc;
  std::int64_t modbus_up_at_ns = 0;  // 0: up
  std::size_t modbus_clients = 0;
  const std::int64_t truth_period = ms_to_ns(settings.truth_interval_ms);
  std::int64_t next_truth = monotonic_ns() + truth_period;
  while (running.load()) {
    {
      std::unique_lock lock(wake_mutex);
      wake.wait_for(lock, std::chrono::milliseconds(10));
    }
    if (!running.load()) break;
    const std::int64_t now = monotonic_ns();

    if (robot_running && !robot.running()) {
      const SimRobotCounters c = robot.counters();
      spdlog::info("rsi: session ended ({}) after {} cycles, {} good replies; next in {} ms", to_string(c.stop_reason),
                   c.cycles, c.good_replies, settings.rsi_restart_ms);
      if (c.stop_reason == SimStopReason::correction_limit) {
        const auto& f = c.trip_from;
        const auto& t = c.trip_to;
        spdlog::warn("rsi: the tripping step: {:.3f} mm, {:.3f} deg; correction {:.3f} {:.3f} {:.3f} {:.3f} {:.3f} {:.3f} "
                     "-> {:.3f} {:.3f} {:.3f} {:.3f} {:.3f} {:.3f}", c.trip_step_mm, c.trip_turn_deg, f[0], f[1], f[2],
                     f[3], f[4], f[5], t[0], t[1], t[2], t[3], t[4], t[5]);
      }
      robot_running = false;
      robot_stopped_ns = now;
    }
    if (!robot_running && now - robot_stopped_ns >= ms_to_ns(settings.rsi_restart_ms)) {
      // The KRL loop first takes the way back to robot.rsi_start, then switches RSI on there.
      const KukaFrame at = robot.tcp_pose();
      const std::uint64_t ipoc = next_first_ipoc(session_first_ipoc, robot_started_ns, robot_stopped_ns);
      robot.start(ipoc);
      session_first_ipoc = ipoc;
      robot_started_ns = now;
      rsi_sessions.fetch_add(1);
      robot_running = true;
      spdlog::info("rsi: session started: the way back from ({:.3f}, {:.3f}, {:.3f}, {:.3f}, {:.3f}, {:.3f}) to "
                   "robot.rsi_start, then RSI_ON (IPOC from {})", at.x_mm, at.y_mm, at.z_mm, at.a_deg, at.b_deg,
                   at.c_deg, ipoc);
    }

    double down_ms = 0;
    {
      std::lock_guard lock(fault_mutex);
      std::swap(down_ms, pending_modbus_down_ms);
    }
    if (down_ms > 0) {
      if (modbus.running()) modbus.stop();
      modbus_up_at_ns = std::max(modbus_up_at_ns, now + ms_to_ns(down_ms));
      spdlog::warn("modbus: server down for {} ms", down_ms);
    }
    if (modbus_up_at_ns != 0 && now >= modbus_up_at_ns) {
      try {
        modbus.start();
        modbus_up_at_ns = 0;
        spdlog::warn("modbus: server up again on port {}", modbus.port());
      } catch (const Error& e) {
        modbus_up_at_ns = now + ms_to_ns(50);
        spdlog::error("modbus: restart failed ({}), retrying", e.what());
      }
    }
    if (const std::size_t clients = modbus.clients(); clients != modbus_clients) {
      spdlog::info("modbus: {} client(s) connected (was {})", clients, modbus_clients);
      modbus_clients = clients;
    }

    if (!settings.truth_path.empty() && now >= next_truth) {
      write_truth();
      next_truth = now + truth_period;
    }
  }
}

void SimCellServer::Impl::write_truth() {
  if (settings.truth_path.empty()) return;
  std::string text;
  {
    std::lock_guard lock(world_mutex);
    text = stepper.truth_json();
  }
  if (write_atomically(settings.truth_path, text)) {
    truth_writes.fetch_add(1);
  } else {
    spdlog::error("truth: cannot write {}", settings.truth_path);
  }
}

}  // namespace pelletcell::sim
