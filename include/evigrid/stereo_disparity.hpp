// Disparity: block matching (the seed's: evigrid's own BlockMatcher, or cv::StereoBM itself, the
// same disparities) or OpenCV's StereoSGBM, selected by config.
// Output is OpenCV's fixed point (CV_16S, disparity × 16); a pixel is valid only when its value
// is > 0: OpenCV marks failed matches with (minDisparity − 1)·16 < 0, and d = 0 (a point at
// infinity) carries no range, so neither may ever reach the model as a distance.
#pragma once

#include <memory>

#include <opencv2/calib3d.hpp>
#include <opencv2/core/mat.hpp>

#include "evigrid/stereo_block_matcher.hpp"
#include "evigrid/stereo_params.hpp"

namespace evigrid {

inline constexpr int kDisparityScale = 16;  // OpenCV's fixed-point factor

/// True when the raw OpenCV disparity carries a usable (finite, positive) disparity.
inline bool disparity_valid(std::int16_t raw) { return raw > 0; }

class DisparityMatcher {
 public:
  explicit DisparityMatcher(const DisparityParams& params);
  /// left, right: grey CV_8UC1 of one size. disparity: CV_16S of that size (reused buffer).
  void compute(const cv::Mat& left, const cv::Mat& right, cv::Mat& disparity);
  [[nodiscard]] const DisparityParams& params() const { return params_; }

 private:
  DisparityParams params_;
  std::unique_ptr<BlockMatcher> own_;   // kBlockMatching when BlockMatcher::supports() the knobs
  cv::Ptr<cv::StereoMatcher> matcher_;  // otherwise
};

}  // namespace evigrid
