// Tags the heap allocations a map makes when it grows by a tile, so that `evigrid bench` (whose
// counting operator new reads the tag, bench/alloc_counter.hpp) counts them apart from the per-frame
// allocations of the mapping path: a map that covers new ground must take memory for it, a frame
// over known ground must not. Costs one thread-local store per new tile; nothing else reads it.
#pragma once

namespace evigrid {

inline thread_local bool t_growing_map = false;

/// Sets a thread-local flag while it lives and restores the previous value (nestable).
class ScopedFlag {
 public:
  explicit ScopedFlag(bool& flag) : flag_(flag), previous_(flag) { flag_ = true; }
  ~ScopedFlag() { flag_ = previous_; }
  ScopedFlag(const ScopedFlag&) = delete;
  ScopedFlag& operator=(const ScopedFlag&) = delete;

 private:
  bool& flag_;
  bool previous_;
};

/// Marks the allocations made on this thread while it lives as the map's growth.
class MapGrowthScope : ScopedFlag {
 public:
  MapGrowthScope() : ScopedFlag(t_growing_map) {}
};

}  // namespace evigrid
