// A scripted pick through the daemon's real drivers against the simulated cell in-process:
// RsiDriver + CorrectionStreamer move the SimRobot, the Modbus gripper driver switches the
// vacuum, and the CellWorld answers. Waits are bounded; nothing here asserts a duration.
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>
#include <thread>

#include "hal/gripper_io/gripper_io.h"
#include "rsi_arm.h"
#include "sim_hal/cell_server/cell_server.h"
#include "stepper_script.h"

using namespace pelletcell;
using namespace pelletcell::sim;
using namespace pelletcell::sim::testing;
using namespace std::chrono_literals;

namespace {

constexpr double kFast = 200, kSlow = 50;  // mm/s: transfers, and the last stretch to a part
// How long a condition that must come may take on a loaded CI machine: generous, since these
// waits end as soon as the condition holds (the simulated vacuum reaches vacuum_ok in ~40 ms).
constexpr auto kGenerous = std::chrono::seconds(5);

template <class Predicate>
bool test_wait(Predicate predicate, std::chrono::milliseconds deadline) {
  const auto end = std::chrono::steady_clock::now() + deadline;
  while (std::chrono::steady_clock::now() < end) {
    if (predicate()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return predicate();
}

// A collector instead of the TCP stream: always streaming, keeps the last profile counters.
class CollectingPublisher : public ProfilePublisher {
 public:
  void start() override {}
  void stop() override {}
  std::uint16_t port() const override { return 0; }
  bool streaming() const override { return true; }
  void publish(const Profile& profile) override {
    counters_.push_back(profile.stamp.counter);
    ++published_;
  }
  std::uint64_t published() const override { return published_; }
  std::uint64_t dropped() const override { return 0; }
  std::vector<std::uint32_t> counters_;  // read after stop()

 private:
  std::uint64_t published_ = 0;
};

struct Cell {
  Cell(std::uint64_t seed, const std::string& fault_script = "") : config(sim_cell_config()), arm(config) {
    SimCellSettings s = settings_from(config, test_pile(), seed);
    s.modbus_port = 0;
    s.scanner_port = 0;
    s.rsi_port = arm.port();
    s.rsi_restart_ms = 200;
    s.realtime_robot = true;  // as pelletcell-sim runs it: a robot clock that load cannot stretch
    s.faults = parse_fault_script(fault_script, "test");
    s.make_publisher = [this](const std::string&, std::uint16_t) {
      auto p = std::make_unique<CollectingPublisher>();
      publisher = p.get();
      return p;
    };
    server = std::make_unique<SimCellServer>(std::move(s));
    server->start();
    GripperIoMap map = config.gripper;
    map.port = server->modbus_port();
    auto settings = gripper::settings_from(map);
    settings.poll_interval_ms = 10;
    settings.backoff_initial_ms = 20;
    settings.backoff_max_ms = 200;
    gripper->configure(settings);
    gripper->activate();
    arm.wait_for_session(1);
  }
  ~Cell() {
    gripper->deactivate();
    server->stop();
  }

  void vacuum(bool on) {
    const auto r = gripper->execute(on ? gripper::GripperCommand::vacuum_on : gripper::GripperCommand::vacuum_off, kGenerous);
    REQUIRE(r.ok);
  }
  // The driver's reading, as the daemon would wait for it.
  bool wait_vacuum_ok(std::chrono::milliseconds timeout) {
    return test_wait([&] {
      const auto s = gripper->status();
      return s.inputs_valid && s.vacuum_ok;
    }, timeout);
  }
  // The vacuum register at `mbar` or more. The driver reads it and the vacuum_ok input one after
  // the other, so a poll can show vacuum ok beside a level read just before it crossed (589 mbar
  // once under load): wait for the level itself.
  bool wait_vacuum_level(double mbar, std::chrono::milliseconds timeout) {
    return test_wait([&] {
      const auto s = gripper->status();
      return s.inputs_valid && s.vacuum_mbar >= mbar;
    }, timeout);
  }
  // Down onto a point from 30 mm above, vacuum on; whether vacuum ok came within the timeout.
  bool try_pick_at(const Eigen::Vector3d& p, std::chrono::milliseconds vacuum_timeout) {
    arm.move_cup(cup_at(p + Eigen::Vector3d(0, 0, 30)), kFast);
    arm.move_cup(cup_at(p), kSlow);
    vacuum(true);
    return wait_vacuum_ok(vacuum_timeout);
  }
  std::chrono::milliseconds daemon_vacuum_timeout() const {
    return std::chrono::milliseconds(static_cast<int>(config.picking.vacuum_timeout_ms));
  }
  // Vacuum off over `tube`: the pellet drops once the vacuum has fallen below the hold level, a
  // process in world time; wait until it has left the cup and landed in the tube or stuck in it.
  bool wait_released_into(int tube) {
    return test_wait([&] {
      bool settled = false;
      server->inspect([&](const CellWorld& w) {
        settled = !w.held_pellet() && (!w.tube(tube).contents.empty() || w.tube(tube).jammed_pellet);
      });
      return settled;
    }, kGenerous);
  }
  nlohmann::json truth() const { return nlohmann::json::parse(server->truth_json()); }

  CellConfig config;
  RsiArm arm;
  CollectingPublisher* publisher = nullptr;
  std::unique_ptr<SimCellServer> server;
  std::unique_ptr<gripper::GripperIo> gripper = gripper::make_modbus_gripper_io();
};

// Pellet 1 stands at (480, 0, 108), its cap at z 116; tube 2's mouth is (700, -12, 180).
const Eigen::Vector3d kCap(480, 0, 116);
const Eigen::Vector3d kTube2(700, -12, 180);

}  // namespace

TEST_CASE("real drivers: a misplaced cup leaks, a sealed cup gives vacuum ok, the pellet lands in the aligned tube",
          "[cell_server][pick][integration]") {
  Cell cell(7, "on sealed 1 rsi_silence 280\non inserted 1 modbus_down 300\n");
  // The cup over the gap between the two pellets: no seal, the generator runs against a leak; the
  // daemon would give up after its vacuum timeout.
  CHECK_FALSE(cell.try_pick_at({500, 0, 116}, cell.daemon_vacuum_timeout()));
  const auto open_cup = cell.gripper->status();
  CHECK(open_cup.vacuum_mbar < 100);
  CHECK_FALSE(open_cup.part_present);
  cell.server->inspect([](const CellWorld& w) { CHECK_FALSE(w.sealed_pellet()); });
  cell.vacuum(false);
  cell.arm.move_cup(cup_at({500, 0, 146}), kSlow);

  REQUIRE(cell.try_pick_at(kCap, kGenerous));
  CHECK(cell.wait_vacuum_level(cell.config.gripper.vacuum_ok_mbar, kGenerous));
  // The seal silenced the robot for 280 ms: past link_lost_cycles (50 cycles = 200 ms; a silence
  // of exactly 200 ms raced that threshold) and inside Timeout (100 cycles): the driver saw the
  // link drop and come back within the same session, and the lift still works.
  CHECK(test_wait([&] { return cell.arm.driver().status().counters.link_losses >= 1; }, kGenerous));
  cell.arm.move_cup(cup_at(kCap + Eigen::Vector3d(0, 0, 84)), kSlow);
  CHECK(cell.arm.driver().session() == 1);
  CHECK(cell.server->robot_counters().sessions == 1);
  cell.server->inspect([](const CellWorld& w) { CHECK(w.held_pellet() == 1); });
  CHECK(cell.gripper->status().part_present);

  // Release 5 mm above the mouth (the pellet's bottom 8 mm below the cup).
  cell.arm.move_cup(cup_at(kTube2 + Eigen::Vector3d(0, 0, 5 + 16)), kFast);
  cell.vacuum(false);
  REQUIRE(cell.wait_released_into(2));
  cell.server->inspect([](const CellWorld& w) {
    CHECK_FALSE(w.held_pellet());
    CHECK(w.tube(2).contents == std::vector<int>{1});
    CHECK_FALSE(w.tube(2).jammed_pellet);
  });
  const auto truth = cell.truth();
  CHECK(truth["tubes"][2] == nlohmann::json::array({1}));
  CHECK(truth["in_bin"] == 1);
  CHECK(truth["events"]["inserted"] == 1);
  CHECK(truth["events"]["sealed"] == 1);

  // The insertion triggered the scripted Modbus outage: the driver reconnects by itself.
  CHECK(test_wait([&] { return cell.gripper->status().connections >= 2 && cell.gripper->status().connected; }, kGenerous));
  CHECK(cell.server->stats().faults_applied == 2);

  // Loop program: after the daemon ends the session, the robot takes the way back to
  // robot.rsi_start (what the generated KRL program does before RSI_ON, docs/daemon.md "Where an
  // RSI session starts") and the new session starts there, not where the robot stood.
  const Eigen::Isometry3d T_base_flange_here = cell.arm.flange();
  const Eigen::Isometry3d T_base_flange_start = to_isometry(cell.config.robot.rsi_start);
  REQUIRE(translation_distance_mm(T_base_flange_here, T_base_flange_start) > 10);
  cell.arm.end_session();
  const KukaFrame restart = cell.arm.wait_for_session(2);
  CHECK(translation_distance_mm(to_isometry(restart), T_base_flange_start) < 0.1);
  CHECK(rotation_distance_deg(to_isometry(restart), T_base_flange_start) < 0.01);
  CHECK(cell.server->stats().rsi_sessions == 2);
  // ... and the new session moves the robot from there.
  cell.arm.move_cup(cup_at(kTube2 + Eigen::Vector3d(0, 0, 60)), kFast);
  CHECK(cell.arm.cup().translation().isApprox(kTube2 + Eigen::Vector3d(0, 0, 60), 1e-3));
}

namespace {

// Pick pellet 1 and release it 2 mm off tube 2's axis (radial clearance 0.3 mm): it jams.
nlohmann::json pick_and_jam(std::uint64_t seed) {
  Cell cell(seed);
  REQUIRE(cell.try_pick_at(kCap, kGenerous));
  cell.arm.move_cup(cup_at(kCap + Eigen::Vector3d(0, 0, 84)), kSlow);
  cell.arm.move_cup(cup_at(kTube2 + Eigen::Vector3d(2, 0, 5 + 16)), kFast);
  cell.vacuum(false);
  REQUIRE(cell.wait_released_into(2));
  cell.server->inspect([](const CellWorld& w) {
    CHECK(w.tube(2).contents.empty());
    CHECK(w.tube(2).jammed_pellet == 1);
  });
  cell.server->stop();
  const auto stats = cell.server->stats();
  CHECK(stats.world_steps > 0);
  CHECK(stats.rejected_steps == 0);
  // Every capture slot since the stream began (counter 0) was captured or counted as missed.
  REQUIRE(cell.publisher->counters_.size() > 2);
  const auto& c = cell.publisher->counters_;
  std::size_t jumps = 0;
  for (std::size_t i = 1; i < c.size(); ++i) jumps += c[i] - c[i - 1] - 1;
  INFO("first " << c.front() << " last " << c.back() << " n " << c.size() << " jumps " << jumps << " captured "
                << stats.profiles_captured << " missed " << stats.profiles_missed);
  CHECK(c.back() + 1 == stats.profiles_captured + stats.profiles_missed);
  CHECK(c.size() == stats.profiles_captured);
  auto truth = cell.truth();
  truth.erase("t_s");
  return truth;
}

}  // namespace

TEST_CASE("real drivers: a pellet released off the tube axis jams; the same seed and commands give the same truth",
          "[cell_server][pick][integration]") {
  const auto first = pick_and_jam(5);
  CHECK(first["jammed"] == nlohmann::json::array({2}));
  CHECK(first["tubes"][2].empty());
  CHECK(first["events"]["jammed"] == 1);
  CHECK(first["events"]["inserted"] == 0);
  const auto second = pick_and_jam(5);
  CHECK(first == second);
}
