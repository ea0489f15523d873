// Counts heap allocations in a benchmark binary by replacing the global operator new/delete.
// Include it in exactly one translation unit of a benchmark executable (the replacements are
// ordinary, non-inline definitions); read evigrid::bench::allocations() around the timed loop.
#pragma once

#include <atomic>
#include <cstdlib>
#include <new>

namespace evigrid::bench {
inline std::atomic<long long> g_allocations{0};
inline long long allocations() { return g_allocations.load(std::memory_order_relaxed); }
}  // namespace evigrid::bench

// noinline: GCC otherwise pairs the inlined malloc/free with new/delete and warns.
__attribute__((noinline)) void* operator new(std::size_t n) {
  evigrid::bench::g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
__attribute__((noinline)) void* operator new[](std::size_t n) { return operator new(n); }
__attribute__((noinline)) void operator delete(void* p) noexcept { std::free(p); }
__attribute__((noinline)) void operator delete[](void* p) noexcept { std::free(p); }
__attribute__((noinline)) void operator delete(void* p, std::size_t) noexcept { std::free(p); }
__attribute__((noinline)) void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
