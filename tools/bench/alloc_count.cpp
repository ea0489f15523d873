// The counting operator new of the evigrid executable (for `evigrid bench`'s allocations per frame),
// and the allocation trace of `evigrid bench --trace-allocations N`: the call stacks of the first N
// counted allocations after the warm-up, printed at the end of the run (symbolise the `(+0x…)`
// offsets with `addr2line -f -C -e <binary or library>`).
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
  bool in_sinks = false;  // made inside the output sinks (counted apart)
  int depth = 0;
  void* frames[kDepth];
};
Trace g_traces[kMaxTraces];  // static storage: recording allocates nothing
std::atomic<int> g_next{0};
std::atomic<int> g_limit{0};
thread_local bool t_recording = false;

void record(std::size_t n) {
  if (t_recording) return;  // backtrace() itself may allocate the first time
  t_recording = true;
  const int i = g_next.fetch_add(1, std::memory_order_relaxed);
  if (i < g_limit.load(std::memory_order_relaxed)) {
    g_traces[i].bytes = n;
    g_traces[i].in_sinks = pipeline::t_in_output_sinks;
    g_traces[i].depth = ::backtrace(g_traces[i].frames, kDepth);
  }
  t_recording = false;
}
}  // namespace

long long process_allocations() { return allocations(); }
long long process_sink_allocations() { return sink_allocations(); }

void start_allocation_trace(int max_traces) {
  if (max_traces <= 0) return;
  void* warm[2];
  (void)::backtrace(warm, 2);  // loads libgcc's unwinder now, not inside an allocation
  g_next.store(0);
  g_limit.store(max_traces < kMaxTraces ? max_traces : kMaxTraces);
  g_allocation_hook.store(&record);
}

void print_allocation_trace(std::FILE* out) {
  g_allocation_hook.store(nullptr);
  const int total = g_next.load();
  const int n = total < g_limit.load() ? total : g_limit.load();
  std::fprintf(out, "allocation trace: %d counted allocation(s) after the warm-up, %d stack(s) below\n", total, n);
  std::fflush(out);
  for (int i = 0; i < n; ++i) {
    std::fprintf(out, "--- allocation %d: %zu bytes%s\n", i, g_traces[i].bytes,
                 g_traces[i].in_sinks ? " (output sinks)" : " (mapping path)");
    std::fflush(out);
    ::backtrace_symbols_fd(g_traces[i].frames, g_traces[i].depth, ::fileno(out));
  }
}

}  // namespace evigrid::bench
