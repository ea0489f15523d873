// tbb::parallel_for over chunks 0..n−1 with the ordering it guarantees made visible to
// ThreadSanitizer. Debian's libtbb is not instrumented, so TSan sees neither the hand-over of a
// stolen chunk to another thread nor the join at the end: every chunk another thread runs, and
// every later reuse of the caller's stack, would be reported as a race (seen in evigrid run under
// test_run_live, where the thread in graph.wait() steals the block matcher's stripes). Under TSan
// this states exactly oneTBB's guarantee: the caller's work before the call happens before every
// chunk, every chunk before the return. Chunks are not ordered with each other, so a race between
// two chunks is still reported. A stolen chunk must read its task (the range and the copy of the
// body that libtbb made) before it can name the caller's sync object; those few reads are made
// with TSan's checks off. Without TSan the annotations compile to nothing.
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
// TSan's interface (libtsan exports them; <sanitizer/tsan_interface.h> of GCC 12 lacks the last two).
extern "C" void __tsan_acquire(void* addr);  // NOLINT(bugprone-reserved-identifier)
extern "C" void __tsan_release(void* addr);  // NOLINT(bugprone-reserved-identifier)
extern "C" void __tsan_ignore_thread_begin();  // NOLINT(bugprone-reserved-identifier)
extern "C" void __tsan_ignore_thread_end();    // NOLINT(bugprone-reserved-identifier)
#endif

namespace evigrid::detail {

/// Runs body(c) for c in [0, n), in parallel with grain 1.
template <class Body>
void parallel_chunks(int n, const Body& body) {
#if defined(EVIGRID_TSAN_ANNOTATIONS)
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
