// tbb::parallel_for over chunks 0..n−1, and what ThreadSanitizer can check of it. Debian's libtbb
// is not instrumented, so TSan sees neither the hand-over of a stolen chunk to another thread nor
// the join at the end: every chunk another thread runs, and every later reuse of the caller's stack,
// is reported as a race (seen in evigrid run under test_run_live, where the thread in graph.wait()
// steals the block matcher's stripes).
//
// Under TSan, by default, the chunks run one after the other on the calling thread: the output is
// the same (chunks are independent, which the normal build's thread-count tests check), and the
// pipeline's own concurrency stays fully checked. With EVIGRID_TSAN_PARALLEL_CHUNKS=1 in the
// environment they run in parallel, with oneTBB's guarantee stated by annotations: the caller's
// work before the call happens before every chunk, every chunk before the return; chunks are not
// ordered with each other, so a race between two chunks is reported. A stolen chunk reads its task
// (range, body copy) with TSan's checks off before it can name the sync objects. What this mode
// cannot order is oneTBB's own bookkeeping after the last chunk (tests/tsan.supp lists it): when
// TSan cannot restore that access's stack, a later reuse of the caller's stack can still be
// reported, so it is for tests of the loops themselves (test_parallel_chunks), not whole runs.
// Without TSan none of this is compiled.
#pragma once

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#if defined(__SANITIZE_THREAD__)
#define EVIGRID_TSAN_ANNOTATIONS 1
#elif defined(__has_feature)
#if __has_feature(thread_sanitizer)
#define EVIGRID_TSAN_ANNOTATIONS 1
#endif
#endif

#if defined(EVIGRID_TSAN_ANNOTATIONS)
#include <cstdlib>
#include <cstring>

// TSan's interface (libtsan exports them; <sanitizer/tsan_interface.h> of GCC 12 lacks the last two).
extern "C" void __tsan_acquire(void* addr);  // NOLINT(bugprone-reserved-identifier)
extern "C" void __tsan_release(void* addr);  // NOLINT(bugprone-reserved-identifier)
extern "C" void __tsan_ignore_thread_begin();  // NOLINT(bugprone-reserved-identifier)
extern "C" void __tsan_ignore_thread_end();    // NOLINT(bugprone-reserved-identifier)
#endif

namespace evigrid::detail {

#if defined(EVIGRID_TSAN_ANNOTATIONS)
/// EVIGRID_TSAN_PARALLEL_CHUNKS=1, read at the first call (a test sets it before that).
inline bool tsan_parallel_chunks() {
  static const bool parallel = [] {
    const char* v = std::getenv("EVIGRID_TSAN_PARALLEL_CHUNKS");
    return v != nullptr && std::strcmp(v, "1") == 0;
  }();
  return parallel;
}
#endif

/// Runs body(c) for c in [0, n), in parallel with grain 1.
template <class Body>
void parallel_chunks(int n, const Body& body) {
#if defined(EVIGRID_TSAN_ANNOTATIONS)
  if (!tsan_parallel_chunks()) {
    for (int c = 0; c < n; ++c) body(c);
    return;
  }
  char spawn = 0;  // sync objects: their addresses only
  char join = 0;
  __tsan_release(&spawn);
  tbb::parallel_for(tbb::blocked_range<int>(0, n, 1), [&](const tbb::blocked_range<int>& r) {
    __tsan_ignore_thread_begin();
    const Body* b = &body;
    char* s = &spawn;
    char* j = &join;
    int begin = r.begin();
    int end = r.end();
    __tsan_ignore_thread_end();
    // Opaque from here: the compiler cannot reload them from the task after the checks are back on.
    asm volatile("" : "+r"(b), "+r"(s), "+r"(j), "+r"(begin), "+r"(end));
    __tsan_acquire(s);
    for (int c = begin; c < end; ++c) (*b)(c);
    __tsan_release(j);
  });
  __tsan_acquire(&join);
#else
  tbb::parallel_for(tbb::blocked_range<int>(0, n, 1), [&](const tbb::blocked_range<int>& r) {
    for (int c = r.begin(); c < r.end(); ++c) body(c);
  });
#endif
}

}  // namespace evigrid::detail
