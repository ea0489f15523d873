// evigrid's own block matcher: the algorithm of OpenCV's cv::StereoBM (Konolige's SAD block
// matching) for the settings this project uses, with every buffer allocated once, so that a
// frame after the first allocates nothing (issue 8). cv::StereoBM builds its stripe buffers and
// its std::vector bookkeeping anew on every compute().
//
// What it computes, as cv::StereoBM with PREFILTER_XSOBEL, minDisparity 0, no ROIs and no
// left-right check (disp12MaxDiff < 0):
//   1. prefilter both images: p = clamp(Sx, -cap, cap) + cap, Sx the 3×3 x-Sobel response
//      (rows reflected at the top and bottom; columns 0 and w−1, and the last row of an odd
//      height, are set to cap);
//   2. for each pixel of the valid rectangle x ∈ [nd−1+b/2, w−b/2), y ∈ [b/2, h−b/2) (b the
//      block size, nd the disparities) and each disparity d ∈ [0, nd): SAD(d) over the b×b block
//      of |pL(x) − pR(x−d)|;
//   3. the best d is the one with the lowest SAD, the largest d on a tie;
//   4. invalid (−16) when the block's texture Σ|pL − cap| < texture_threshold, or when a
//      disparity outside best ± 1 has SAD ≤ min·(1 + uniqueness/100) (integer arithmetic);
//   5. sub-pixel: with p = SAD(d−1), n = SAD(d+1) (index order reversed: p is the next lower
//      disparity) out = ((d·256 + (p−n)·256 / (p + n − 2·min + |p − n|)) + 15) >> 4, no
//      interpolation at d = 0 or nd − 1; CV_16S, disparity × 16;
//   6. speckle filter: 4-connected regions of valid pixels whose neighbours differ by at most
//      speckle_range (in the ×16 units, as cv::StereoBM passes it) with at most speckle_window
//      pixels become invalid.
// Pixels outside the valid rectangle are −16. Integer arithmetic throughout, so the result is
// the same for any thread count and any stripe split (stripes only bound the work per task).
#pragma once

#include <cstdint>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "evigrid/stereo_params.hpp"

namespace evigrid {

class BlockMatcher {
 public:
  explicit BlockMatcher(const DisparityParams& params);

  /// True when the parameters fit this matcher: 16-bit block sums (block² · 2·cap ≤ 32767, i.e.
  /// the block ≤ 21 px with cap ≤ 31, cv::StereoBM's own 16-bit path) and 1 ≤ cap ≤ 63.
  [[nodiscard]] static bool supports(const DisparityParams& params);

  /// left, right: grey CV_8UC1 of one size; disparity: CV_16SC1 of that size (created if it is
  /// not). Buffers are sized on the first call for an image size and reused afterwards.
  void compute(const cv::Mat& left, const cv::Mat& right, cv::Mat& disparity);

  /// Tuning: the stereo rows are cut into at most this many stripes (tasks); default: twice the
  /// hardware threads. The result does not depend on it.
  void set_max_stripes(int n);

 private:
  struct Stripe {
    std::vector<std::uint16_t> column_sad;  // per left column x, nd block-column sums
    std::vector<std::int32_t> column_texture;  // per left column, texture column sum
  };

  void allocate(int width, int height);
  void prefilter(const cv::Mat& src, cv::Mat& dst, int row_begin, int row_end) const;
  void match_rows(int stripe, int row_begin, int row_end, cv::Mat& disparity);
  void filter_speckles(cv::Mat& disparity);

  DisparityParams params_;
  int max_stripes_ = 0;
  int width_ = 0, height_ = 0;
  cv::Mat pre_left_, pre_right_;   // prefiltered images (CV_8U)
  std::vector<Stripe> stripes_;
  std::vector<std::uint8_t> texture_tab_;  // |p − cap|
  // Speckle filter: the disparity with a one-pixel invalid border, a label per (padded) pixel, the
  // flood-fill stack, per label "small region".
  std::vector<std::int16_t> padded_;
  std::vector<std::int32_t> labels_;
  std::vector<std::int32_t> stack_;
  std::vector<std::uint8_t> small_region_;
};

}  // namespace evigrid
