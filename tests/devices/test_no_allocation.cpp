// Proves that RsiMotion's real-time handler allocates nothing: global operator new/delete are
// replaced in this executable and count allocations on the RSI thread (marked by a probe that
// RsiMotion calls on that thread every cycle) while counting is on. Covered meanwhile: moves,
// a stop, and a session restart whose streamer is rebuilt off the RSI thread and handed over.
#include <catch2/catch.hpp>

#include <cstdlib>
#include <future>
#include <new>

#include "core/common/error.h"
#include "tests/devices/devices_test_support.h"
#include "tests/support/thread_allocation_counter.h"

namespace {
std::atomic<std::uint64_t> g_probe_cycles{0};

class MarkingProbe : public pelletcell::rsi::RsiCycleHandler {
 public:
  void on_cycle(const pelletcell::rsi::RsiCycle&, pelletcell::rsi::RsiCommand&) noexcept override {
    alloc_count::marked_thread = true;
    g_probe_cycles.fetch_add(1, std::memory_order_relaxed);
  }
};
}  // namespace

using namespace devices_test;

TEST_CASE("the counter sees allocations on a marked thread") {
  std::thread([] {
    alloc_count::marked_thread = true;
    alloc_count::counting = true;
    auto* p = new int(3);
    alloc_count::counting = false;
    delete p;
  }).join();
  CHECK(alloc_count::allocations.exchange(0) == 1);
}

TEST_CASE("the RSI handler allocates nothing: moves, a stop and a session restart") {
  const CellConfig cell = sim_cell();
  MarkingProbe probe;
  RobotRig rig(cell.robot, &probe);
  REQUIRE(wait_until([] { return g_probe_cycles.load() > 20; }));

  alloc_count::allocations = 0;
  alloc_count::counting = true;
  rig.motion.move_linear(flange(530, 20, 470, 3, 0, 178), 200);
  const Eigen::Isometry3d before_interrupted = rig.robot_pose();
  auto interrupted = std::async(std::launch::async, [&] { rig.motion.move_linear(flange(650, 0, 470), 100); });
  // Stop only once the move is under way: a stop at rest is not carried into the next move, so a
  // stop that came before the async move began (a fixed 300 ms sleep did, on a loaded machine)
  // would let the move finish and not throw.
  REQUIRE(wait_until([&] { return translation_distance_mm(rig.robot_pose(), before_interrupted) > 10; }, 10.0));
  rig.motion.stop_motion();
  CHECK_THROWS_AS(interrupted.get(), MotionInterrupted);
  const std::uint64_t cycles_before_restart = g_probe_cycles.load();
  rig.restart_session();
  // The robot went back to robot.rsi_start on its own: reported once, then moves go on.
  CHECK_THROWS_AS(rig.motion.move_linear(flange(480, -20, 500), 200), DeviceError);
  rig.motion.move_linear(flange(480, -20, 500), 200);
  alloc_count::counting = false;

  CHECK(rig.motion.status().counters.streamers_built == 2);
  CHECK(g_probe_cycles.load() > cycles_before_restart + 50);
  CHECK(alloc_count::allocations.load() == 0);
}
