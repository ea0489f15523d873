// The counting operator new of the evigrid executable (for `evigrid bench`'s allocations per frame),
// and the allocation trace of `evigrid bench --trace-allocations N`: the call stacks of the first N
// counted allocations after the warm-up of the mapping path and, apart, of the output sinks (so that
// the sinks' many do not crowd out the mapping path's few), printed at the end of the run (symbolise
// the `(+0x…)` offsets with `addr2line -f -C -e <binary or library>`).
#include <execinfo.h>

#include <atomic>
#include <cstdio>

#include "bench/alloc_counter.hpp"
#include "tools/bench/latency.hpp"

namespace evigrid::bench {

namespace {
constexpr int kMaxTraces = 256;
constexpr int kDepth = 28;
struct Trace {
  std::size_t bytes = 0;
  int depth = 0;
  void* frames[kDepth];
};
// Index 0: the mapping path, 1: the output sinks (counted apart). Static storage: recording
// allocates nothing.
Trace g_traces[2][kMaxTraces];
std::atomic<int> g_next[2]{0, 0};
std::atomic<int> g_limit{0};
std::atomic<int> g_marked[2]{0, 0};  // g_next at the last unit's end
thread_local bool t_recording = false;

void record(std::size_t n) {
  // backtrace() itself may allocate the first time; map growth is counted apart, not traced.
  if (t_recording || t_growing_map) return;
  t_recording = true;
  const int kind = pipeline::t_in_output_sinks ? 1 : 0;
  const int i = g_next[kind].fetch_add(1, std::memory_order_relaxed);
  if (i < g_limit.load(std::memory_order_relaxed)) {
    g_traces[kind][i].bytes = n;
    g_traces[kind][i].depth = ::backtrace(g_traces[kind][i].frames, kDepth);
  }
  t_recording = false;
}
}  // namespace

long long process_allocations() { return allocations(); }
long long process_sink_allocations() { return sink_allocations(); }
long long process_map_growth_allocations() { return map_growth_allocations(); }

void start_allocation_trace(int max_traces) {
  if (max_traces <= 0) return;
  void* warm[2];
  (void)::backtrace(warm, 2);  // loads libgcc's unwinder now, not inside an allocation
  g_next[0].store(0);
  g_next[1].store(0);
  g_marked[0].store(0);
  g_marked[1].store(0);
  g_limit.store(max_traces < kMaxTraces ? max_traces : kMaxTraces);
  g_allocation_hook.store(&record);
}

void mark_allocation_trace() {
  for (int kind = 0; kind < 2; ++kind) g_marked[kind].store(g_next[kind].load(std::memory_order_relaxed));
}

void print_allocation_trace(std::FILE* out) {
  g_allocation_hook.store(nullptr);
  for (int kind = 0; kind < 2; ++kind) {
    const char* what = kind == 0 ? "mapping path" : "output sinks";
    const int total = g_marked[kind].load();
    const int n = total < g_limit.load() ? total : g_limit.load();
    std::fprintf(out, "allocation trace, %s: %d counted allocation(s) from the warm-up to the last unit, %d stack(s) below\n", what,
                 total, n);
    std::fflush(out);
    for (int i = 0; i < n; ++i) {
      std::fprintf(out, "--- allocation %d: %zu bytes (%s)\n", i, g_traces[kind][i].bytes, what);
      std::fflush(out);
      ::backtrace_symbols_fd(g_traces[kind][i].frames, g_traces[kind][i].depth, ::fileno(out));
    }
  }
}

}  // namespace evigrid::bench
