// The counting operator new of the evigrid executable (for `evigrid bench`'s allocations per frame).
#include "bench/alloc_counter.hpp"
#include "tools/bench/latency.hpp"

namespace evigrid::bench {
long long process_allocations() { return allocations(); }
}  // namespace evigrid::bench
