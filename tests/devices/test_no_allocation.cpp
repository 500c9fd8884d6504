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

namespace {
thread_local bool tls_on_rsi_thread = false;
std::atomic<bool> g_counting{false};
std::atomic<std::uint64_t> g_rsi_thread_allocations{0};
std::atomic<std::uint64_t> g_probe_cycles{0};

void note_allocation() {
  if (tls_on_rsi_thread && g_counting.load(std::memory_order_relaxed)) g_rsi_thread_allocations.fetch_add(1);
}

class MarkingProbe : public pelletcell::rsi::RsiCycleHandler {
 public:
  void on_cycle(const pelletcell::rsi::RsiCycle&, pelletcell::rsi::RsiCommand&) noexcept override {
    tls_on_rsi_thread = true;
    g_probe_cycles.fetch_add(1, std::memory_order_relaxed);
  }
};
}  // namespace

// These replacements pair malloc with free; gcc 12 inlines std::allocator's call to the
// replaced operator new, assumes the standard one and warns about free() (a false positive).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t size) {
  note_allocation();
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) { return operator new(size); }
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  note_allocation();
  return std::malloc(size == 0 ? 1 : size);
}
void* operator new[](std::size_t size, const std::nothrow_t& tag) noexcept { return operator new(size, tag); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop

using namespace devices_test;

TEST_CASE("the counter sees allocations on a marked thread") {
  std::thread([] {
    tls_on_rsi_thread = true;
    g_counting = true;
    auto* p = new int(3);
    g_counting = false;
    delete p;
  }).join();
  CHECK(g_rsi_thread_allocations.exchange(0) == 1);
}

TEST_CASE("the RSI handler allocates nothing: moves, a stop and a session restart") {
  const CellConfig cell = sim_cell();
  MarkingProbe probe;
  RobotRig rig(cell.robot, &probe);
  REQUIRE(wait_until([] { return g_probe_cycles.load() > 20; }));

  g_rsi_thread_allocations = 0;
  g_counting = true;
  rig.motion.move_linear(flange(530, 20, 470, 3, 0, 178), 200);
  auto interrupted = std::async(std::launch::async, [&] { rig.motion.move_linear(flange(650, 0, 470), 100); });
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  rig.motion.stop_motion();
  CHECK_THROWS_AS(interrupted.get(), MotionInterrupted);
  const std::uint64_t cycles_before_restart = g_probe_cycles.load();
  rig.restart_session();
  rig.motion.move_linear(flange(480, -20, 500), 200);
  g_counting = false;

  CHECK(rig.motion.status().counters.streamers_built == 2);
  CHECK(g_probe_cycles.load() > cycles_before_restart + 50);
  CHECK(g_rsi_thread_allocations.load() == 0);
}
