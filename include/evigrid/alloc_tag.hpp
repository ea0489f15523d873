// Tags the heap allocations a map makes when it grows by a tile, so that `evigrid bench` (whose
// counting operator new reads the tag, bench/alloc_counter.hpp) counts them apart from the per-frame
// allocations of the mapping path: a map that covers new ground must take memory for it, a frame
// over known ground must not. Costs one thread-local store per new tile; nothing else reads it.
#pragma once

namespace evigrid {

inline thread_local bool t_growing_map = false;

/// Marks the allocations made on this thread while it lives (nestable).
class MapGrowthScope {
 public:
  MapGrowthScope() : previous_(t_growing_map) { t_growing_map = true; }
  ~MapGrowthScope() { t_growing_map = previous_; }
  MapGrowthScope(const MapGrowthScope&) = delete;
  MapGrowthScope& operator=(const MapGrowthScope&) = delete;

 private:
  bool previous_;
};

}  // namespace evigrid
