// evigrid/parallel_chunks.hpp: every chunk runs once. Under the tsan preset this binary switches the
// chunks to their annotated parallel mode (EVIGRID_TSAN_PARALLEL_CHUNKS=1; without it they run in
// order on the calling thread there): chunks that other threads steal read and write the caller's
// stack without a report. Without the annotations TSan reports these accesses in most runs and
// this test fails with its exit code. In other builds the variable changes nothing.
#include "evigrid/parallel_chunks.hpp"

#include <array>
#include <atomic>
#include <cstdlib>
#include <numeric>
#include <vector>

#include <gtest/gtest.h>

namespace evigrid::detail {
namespace {

// Before the first parallel_chunks call (which reads it once) and before any test starts a thread.
const bool kParallelUnderTsan = setenv("EVIGRID_TSAN_PARALLEL_CHUNKS", "1", 1) == 0;

// Frames in parallel, as the pipeline runs several stereo frames at once, each splitting its own
// work: chunks are stolen across frames and threads.
void run_frames() {
  constexpr int kFrames = 16;
  constexpr int kChunks = 64;
  std::array<std::atomic<int>, kFrames * kChunks> runs{};
  std::array<long, kFrames> sums{};
  parallel_chunks(kFrames, [&](int f) {
    std::vector<int> input(kChunks);  // the caller's data, written before the call
    std::iota(input.begin(), input.end(), f * 1000);
    std::vector<int> output(kChunks, -1);
    parallel_chunks(kChunks, [&](int c) {
      runs[static_cast<std::size_t>(f * kChunks + c)].fetch_add(1, std::memory_order_relaxed);
      output[static_cast<std::size_t>(c)] = 2 * input[static_cast<std::size_t>(c)];
    });
    sums[static_cast<std::size_t>(f)] = std::accumulate(output.begin(), output.end(), 0L);  // after the join
  });
  for (const auto& r : runs) EXPECT_EQ(r.load(), 1);
  for (int f = 0; f < kFrames; ++f) {
    // 2 · Σ_{c<64} (1000 f + c) = 128 000 f + 4032
    EXPECT_EQ(sums[static_cast<std::size_t>(f)], 128000L * f + 4032L) << "frame " << f;
  }
}

TEST(ParallelChunks, EveryChunkRunsOnceAndSeesTheCallersData) {
  ASSERT_TRUE(kParallelUnderTsan);
#if defined(EVIGRID_TSAN_ANNOTATIONS)
  ASSERT_TRUE(tsan_parallel_chunks()) << "under TSan this test is for the parallel mode";
#endif
  for (int repeat = 0; repeat < 20; ++repeat) {  // often enough that chunks are stolen
    SCOPED_TRACE(repeat);
    run_frames();
  }
}

TEST(ParallelChunks, NoChunksRunsNothing) {
  int calls = 0;
  parallel_chunks(0, [&](int) { ++calls; });
  EXPECT_EQ(calls, 0);
}

}  // namespace
}  // namespace evigrid::detail
