#pragma once
// Counts heap allocations made on one marked thread (the RSI thread) while counting is on: the
// proof that a real-time cycle allocates nothing. Replaces the global operator new/delete of the
// test executable, so include it in exactly ONE translation unit of that executable.
#include <atomic>
#include <cstdint>
#include <cstdlib>
#include <new>

namespace alloc_count {
inline thread_local bool marked_thread = false;  // set by the code under test's thread (a probe)
inline std::atomic<bool> counting{false};
inline std::atomic<std::uint64_t> allocations{0};

inline void note_allocation() {
  if (marked_thread && counting.load(std::memory_order_relaxed)) allocations.fetch_add(1);
}
}  // namespace alloc_count

// These replacements pair malloc with free; gcc 12 inlines std::allocator's call to the
// replaced operator new, assumes the standard one and warns about free() (a false positive).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t size) {
  alloc_count::note_allocation();
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) { return operator new(size); }
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  alloc_count::note_allocation();
  return std::malloc(size == 0 ? 1 : size);
}
void* operator new[](std::size_t size, const std::nothrow_t& tag) noexcept { return operator new(size, tag); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop
