// Counts heap allocations in a benchmark binary by replacing the global operator new/delete.
// Include it in exactly one translation unit of a benchmark executable (the replacements are
// ordinary, non-inline definitions); read evigrid::bench::allocations() around the timed loop.
#pragma once

#include <atomic>
#include <cstdlib>
#include <new>

#include "evigrid/alloc_tag.hpp"
#include "pipeline/alloc_scope.hpp"

// What it counts: every call of the global operator new / new[] (plain, aligned and nothrow).
// Memory taken with malloc, calloc, posix_memalign directly — cv::fastMalloc (every cv::Mat
// buffer), libpng, zlib, oneTBB's scalable allocator — is NOT counted.
// Allocations made while a thread runs the pipeline's output sinks (pipeline/alloc_scope.hpp) are
// counted in both g_allocations and g_sink_allocations; those made while a map grows by a tile
// (evigrid/alloc_tag.hpp; also a sink's per-tile cache) in g_allocations and g_map_growth_allocations
// only.
namespace evigrid::bench {
inline std::atomic<long long> g_allocations{0};
inline std::atomic<long long> g_sink_allocations{0};
inline std::atomic<long long> g_map_growth_allocations{0};
inline long long allocations() { return g_allocations.load(std::memory_order_relaxed); }
inline long long sink_allocations() { return g_sink_allocations.load(std::memory_order_relaxed); }
inline long long map_growth_allocations() { return g_map_growth_allocations.load(std::memory_order_relaxed); }
/// Called (when set) with the size of every counted allocation: `evigrid bench --trace-allocations`
/// records the call stacks of allocations after the warm-up with it.
inline std::atomic<void (*)(std::size_t)> g_allocation_hook{nullptr};
inline void count_allocation(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (t_growing_map) {  // new ground, wherever it is recorded (the map, a sink's per-tile cache)
    g_map_growth_allocations.fetch_add(1, std::memory_order_relaxed);
  } else if (pipeline::t_in_output_sinks) {
    g_sink_allocations.fetch_add(1, std::memory_order_relaxed);
  }
  if (auto* hook = g_allocation_hook.load(std::memory_order_relaxed)) hook(n);
}
}  // namespace evigrid::bench

// noinline: GCC otherwise pairs the inlined malloc/free with new/delete and warns.
__attribute__((noinline)) void* operator new(std::size_t n) {
  evigrid::bench::count_allocation(n);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
__attribute__((noinline)) void* operator new[](std::size_t n) { return operator new(n); }
__attribute__((noinline)) void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  evigrid::bench::count_allocation(n);
  return std::malloc(n == 0 ? 1 : n);
}
__attribute__((noinline)) void* operator new[](std::size_t n, const std::nothrow_t& t) noexcept {
  return operator new(n, t);
}
__attribute__((noinline)) void* operator new(std::size_t n, std::align_val_t a) {
  evigrid::bench::count_allocation(n);
  const std::size_t al = static_cast<std::size_t>(a);
  if (void* p = std::aligned_alloc(al, (n + al - 1) / al * al)) return p;  // size: a multiple of the alignment
  throw std::bad_alloc();
}
__attribute__((noinline)) void* operator new[](std::size_t n, std::align_val_t a) { return operator new(n, a); }
__attribute__((noinline)) void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
__attribute__((noinline)) void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
__attribute__((noinline)) void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
__attribute__((noinline)) void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
__attribute__((noinline)) void operator delete(void* p) noexcept { std::free(p); }
__attribute__((noinline)) void operator delete[](void* p) noexcept { std::free(p); }
__attribute__((noinline)) void operator delete(void* p, std::size_t) noexcept { std::free(p); }
__attribute__((noinline)) void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
