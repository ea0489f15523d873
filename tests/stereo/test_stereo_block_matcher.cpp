// evigrid's BlockMatcher against cv::StereoBM with the same knobs: textured pairs with known
// shifts (constant, stepped, slanted with sub-pixel disparities), the test-scene renderer's road
// with boxes and the simulator's rendering; the same result for any thread count and stripe split;
// no heap allocation from the second frame on (counted with the benchmarks' operator new).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iostream>
#include <random>

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <tbb/task_arena.h>

#include "bench/alloc_counter.hpp"
#include "evigrid/stereo_block_matcher.hpp"
#include "evigrid/stereo_disparity.hpp"
#include "evigrid/stereo_prepare.hpp"
#include "tests/stereo/stereo_test_scene.hpp"
#include "tests/support/opencv_one_thread.hpp"
#include "tools/sim/render.hpp"
#include "tools/sim/scene.hpp"

namespace evigrid {
namespace {

cv::Mat opencv_bm(const DisparityParams& p, const cv::Mat& l, const cv::Mat& r) {
  auto bm = cv::StereoBM::create(p.num_disparities, p.block_size);
  bm->setMinDisparity(0);
  bm->setPreFilterType(cv::StereoBM::PREFILTER_XSOBEL);
  bm->setPreFilterCap(p.prefilter_cap);
  bm->setTextureThreshold(p.texture_threshold);
  bm->setUniquenessRatio(p.uniqueness_ratio);
  bm->setSpeckleWindowSize(p.speckle_window);
  bm->setSpeckleRange(p.speckle_range);
  bm->setDisp12MaxDiff(-1);
  cv::Mat d;
  const test::OpenCvOnOneThread one_thread;
  bm->compute(l, r, d);
  return d;
}

cv::Mat own_bm(const DisparityParams& p, const cv::Mat& l, const cv::Mat& r) {
  BlockMatcher m(p);
  cv::Mat d;
  m.compute(l, r, d);
  return d;
}

struct Agreement {
  long long pixels = 0, equal = 0, valid = 0;
  long long invalid_mismatch = 0;  // valid in one, invalid in the other
  int max_diff = 0;                // where both are valid [1/16 px]
  [[nodiscard]] double equal_frac() const { return static_cast<double>(equal) / static_cast<double>(pixels); }
};

Agreement compare(const cv::Mat& a, const cv::Mat& b) {
  Agreement g;
  for (int y = 0; y < a.rows; ++y) {
    for (int x = 0; x < a.cols; ++x) {
      const int u = a.at<std::int16_t>(y, x), v = b.at<std::int16_t>(y, x);
      ++g.pixels;
      if (u == v) ++g.equal;
      if (u != -16) ++g.valid;
      if ((u == -16) != (v == -16)) {
        ++g.invalid_mismatch;
      } else if (u != -16) {
        g.max_diff = std::max(g.max_diff, std::abs(u - v));
      }
    }
  }
  return g;
}

/// Two-octave value noise, grey 0..255 (deterministic).
cv::Mat texture(int width, int height, std::uint32_t seed) {
  std::mt19937 rng(seed);
  cv::Mat coarse(height / 8 + 2, width / 8 + 2, CV_32F), fine(height, width, CV_32F);
  cv::randu(coarse, 0.0, 1.0);
  std::normal_distribution<float> n(0.0F, 1.0F);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) fine.at<float>(y, x) = n(rng);
  }
  cv::Mat out(height, width, CV_8UC1);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const float fy = static_cast<float>(y) / 8.0F, fx = static_cast<float>(x) / 8.0F;
      const int iy = static_cast<int>(fy), ix = static_cast<int>(fx);
      const float a = fx - static_cast<float>(ix), b = fy - static_cast<float>(iy);
      const float c = (coarse.at<float>(iy, ix) * (1 - a) + coarse.at<float>(iy, ix + 1) * a) * (1 - b) +
                      (coarse.at<float>(iy + 1, ix) * (1 - a) + coarse.at<float>(iy + 1, ix + 1) * a) * b;
      out.at<std::uint8_t>(y, x) = cv::saturate_cast<std::uint8_t>(40.0F + 170.0F * c + 12.0F * fine.at<float>(y, x));
    }
  }
  return out;
}

/// right = T, left(x, y) = T(x − d(x, y), y): left pixel x matches right pixel x − d. d may be
/// fractional (linear interpolation of T) and vary over the image.
template <typename Disparity>
void shifted_pair(int width, int height, Disparity disparity, cv::Mat& left, cv::Mat& right, std::uint32_t seed = 3) {
  constexpr int kMargin = 40;
  const cv::Mat t = texture(width + 2 * kMargin, height, seed);
  right = t.colRange(kMargin, kMargin + width).clone();
  left.create(height, width, CV_8UC1);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const double s = kMargin + x - disparity(x, y);
      const int i = static_cast<int>(std::floor(s));
      const double a = s - i;
      const double v = t.at<std::uint8_t>(y, i) * (1 - a) + t.at<std::uint8_t>(y, i + 1) * a;
      left.at<std::uint8_t>(y, x) = cv::saturate_cast<std::uint8_t>(v);
    }
  }
}

DisparityParams default_params() { return DisparityParams{}; }  // the shipped knobs (config/sim.yaml)

void expect_agrees(const Agreement& g, const char* what) {
  SCOPED_TRACE(what);
  std::cout << what << ": " << g.equal << " of " << g.pixels << " pixels equal, " << g.valid << " valid\n";
  EXPECT_GE(g.equal_frac(), 0.995) << g.equal << " of " << g.pixels << " equal";
  EXPECT_EQ(g.invalid_mismatch, 0);
  EXPECT_LE(g.max_diff, 1);
}

TEST(BlockMatcher, ConstantShiftEqualsStereoBmAndTheShift) {
  for (const int d : {0, 5, 13, 31}) {
    cv::Mat l, r;
    shifted_pair(640, 480, [d](int, int) { return static_cast<double>(d); }, l, r, static_cast<std::uint32_t>(d + 1));
    const DisparityParams p = default_params();
    const cv::Mat ours = own_bm(p, l, r);
    const Agreement g = compare(ours, opencv_bm(p, l, r));
    expect_agrees(g, "constant shift");
    EXPECT_GT(g.valid, 640 * 480 / 2);
    // And the disparity is the shift: the matcher is right, not only OpenCV-compatible.
    long long right_d = 0, valid = 0;
    for (int y = 0; y < 480; ++y) {
      for (int x = 0; x < 640; ++x) {
        const int v = ours.at<std::int16_t>(y, x);
        if (v == -16) continue;
        ++valid;
        if (std::abs(v - 16 * d) <= 8) ++right_d;
      }
    }
    EXPECT_GT(right_d, valid * 95 / 100) << "shift " << d;
  }
}

TEST(BlockMatcher, SteppedAndSlantedShiftsEqualStereoBm) {
  cv::Mat l, r;
  // Three vertical bands at 8, 20 and 27 px, a slanted plane (sub-pixel disparities) below.
  shifted_pair(
      640, 480,
      [](int x, int y) {
        if (y > 300) return 4.0 + 20.0 * (y - 300) / 180.0 + 0.01 * x;
        return x < 200 ? 8.0 : x < 420 ? 20.0 : 27.0;
      },
      l, r);
  const DisparityParams p = default_params();
  const Agreement g = compare(own_bm(p, l, r), opencv_bm(p, l, r));
  expect_agrees(g, "stepped + slanted");
  EXPECT_GT(g.valid, 640 * 480 / 2);
}

TEST(BlockMatcher, OtherKnobsEqualStereoBm) {
  cv::Mat l, r;
  shifted_pair(
      500, 300, [](int x, int y) { return 3.0 + 25.0 * x / 500.0 + (y > 150 ? 6.0 : 0.0); }, l, r, 9);
  // A flat patch (no texture) and a repeated pattern (ambiguous) exercise the two checks.
  l.rowRange(20, 80).colRange(100, 200).setTo(cv::Scalar(120));
  r.rowRange(20, 80).colRange(90, 190).setTo(cv::Scalar(120));
  for (int y = 200; y < 260; ++y) {
    for (int x = 300; x < 420; ++x) {
      l.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>(((x / 3) % 2) * 120 + 60);
      r.at<std::uint8_t>(y, x - 10) = static_cast<std::uint8_t>(((x / 3) % 2) * 120 + 60);
    }
  }
  struct Case {
    int nd, block, cap, texture, uniqueness, speckle_window, speckle_range;
  };
  for (const Case c : {Case{32, 15, 31, 10, 10, 100, 2}, Case{16, 5, 31, 0, 0, 0, 0}, Case{48, 21, 31, 30, 25, 50, 16},
                       Case{64, 9, 15, 5, 5, 200, 32}, Case{32, 11, 63, 10, 15, 100, 2},
                       Case{80, 7, 31, 10, 10, 100, 2}}) {  // > 64: the generic (not register) path
    DisparityParams p;
    p.num_disparities = c.nd;
    p.block_size = c.block;
    p.prefilter_cap = c.cap;
    p.texture_threshold = c.texture;
    p.uniqueness_ratio = c.uniqueness;
    p.speckle_window = c.speckle_window;
    p.speckle_range = c.speckle_range;
    ASSERT_TRUE(BlockMatcher::supports(p));
    const std::string what = "nd " + std::to_string(c.nd) + " block " + std::to_string(c.block) + " cap " +
                             std::to_string(c.cap);
    expect_agrees(compare(own_bm(p, l, r), opencv_bm(p, l, r)), what.c_str());
  }
}

TEST(BlockMatcher, RenderedRoadWithBoxesEqualsStereoBm) {
  test::TestScene sc;
  sc.camera = test::test_camera(640, 1.8, 0.0);
  sc.boxes.push_back(test::TestBox{12.0, 13.5, -1.0, 1.0, 0.0, 1.5});
  sc.boxes.push_back(test::TestBox{6.0, 6.3, -3.0, 3.0, 2.0, 2.3});
  sc.boxes.push_back(test::TestBox{18.0, 19.0, 3.0, 5.0, 0.0, 2.0});
  const StereoPair pair = test::render_test_pair(sc, false);
  const DisparityParams p = default_params();
  const Agreement g = compare(own_bm(p, pair.left, pair.right), opencv_bm(p, pair.left, pair.right));
  expect_agrees(g, "test scene");
  EXPECT_GT(g.valid, 20000);
}

TEST(BlockMatcher, SimulatorFrameEqualsStereoBm) {
  const sim::Scene s = sim::make_scenario("box", 11);
  sim::Rng rng(11);
  const StereoPair pair = sim::render_stereo(s, s.start + Micros(500000), rng);
  StereoCamera cam;
  cam.width = pair.left.cols;
  cam.height = pair.left.rows;
  ImagePreparer prep(cam, ImagePrepParams{});
  ASSERT_EQ(prep.prepare(pair.left, pair.right, pair.format), PrepStatus::kOk);
  const DisparityParams p = default_params();
  const Agreement g = compare(own_bm(p, prep.left(), prep.right()), opencv_bm(p, prep.left(), prep.right()));
  expect_agrees(g, "simulator");
  EXPECT_GT(g.valid, 20000);
}

TEST(BlockMatcher, SameResultForAnyThreadCountAndStripeSplit) {
  cv::Mat l, r;
  shifted_pair(640, 480, [](int x, int y) { return 2.0 + 0.04 * x + 0.01 * y; }, l, r, 5);
  const DisparityParams p = default_params();
  cv::Mat one;
  tbb::task_arena(1).execute([&] {
    BlockMatcher m(p);
    m.set_max_stripes(1);
    m.compute(l, r, one);
  });
  for (const int threads : {1, 2, 4}) {
    for (const int stripes : {2, 3, 7, 13}) {
      cv::Mat d;
      tbb::task_arena(threads).execute([&] {
        BlockMatcher m(p);
        m.set_max_stripes(stripes);
        m.compute(l, r, d);
      });
      EXPECT_EQ(cv::countNonZero(d != one), 0) << threads << " threads, " << stripes << " stripes";
    }
  }
}

TEST(BlockMatcher, SecondFrameDoesNotAllocate) {
  cv::Mat l1, r1, l2, r2;
  shifted_pair(640, 480, [](int, int) { return 12.0; }, l1, r1, 1);
  shifted_pair(640, 480, [](int x, int) { return 4.0 + 0.03 * x; }, l2, r2, 2);
  DisparityParams p = default_params();
  DisparityMatcher m(p);
  cv::Mat d(480, 640, CV_16SC1);
  m.compute(l1, r1, d);
  const long long before = bench::allocations();
  m.compute(l2, r2, d);
  m.compute(l1, r1, d);
  EXPECT_EQ(bench::allocations() - before, 0);
  // The counter counts: cv::StereoBM allocates on every call (its stripe buffers' vectors).
  p.matcher = MatcherKind::kOpenCvBlockMatching;
  DisparityMatcher cvm(p);
  cvm.compute(l1, r1, d);
  const long long before_cv = bench::allocations();
  cvm.compute(l2, r2, d);
  EXPECT_GT(bench::allocations() - before_cv, 0);
}

TEST(BlockMatcher, KnobsBeyondSixteenBitSumsFallBackToStereoBm) {
  DisparityParams p;
  p.block_size = 25;  // 25² · 62 > 2^15
  EXPECT_FALSE(BlockMatcher::supports(p));
  p.block_size = 21;
  EXPECT_TRUE(BlockMatcher::supports(p));
  p.prefilter_cap = 40;
  EXPECT_FALSE(BlockMatcher::supports(p));
}

}  // namespace
}  // namespace evigrid
