// Disparity matchers (see stereo_disparity.hpp).
#include "evigrid/stereo_disparity.hpp"

namespace evigrid {

DisparityMatcher::DisparityMatcher(const DisparityParams& params) : params_(params) {
  if (params.matcher == MatcherKind::kBlockMatching && BlockMatcher::supports(params)) {
    own_ = std::make_unique<BlockMatcher>(params);
  } else if (params.matcher != MatcherKind::kSemiGlobal) {
    // cv::StereoBM: asked for, or knobs beyond the own matcher's 16-bit sums (block > 21 px or
    // cap > 31).
    auto bm = cv::StereoBM::create(params.num_disparities, params.block_size);
    bm->setMinDisparity(0);
    bm->setPreFilterType(cv::StereoBM::PREFILTER_XSOBEL);
    bm->setPreFilterCap(params.prefilter_cap);
    bm->setTextureThreshold(params.texture_threshold);
    bm->setUniquenessRatio(params.uniqueness_ratio);
    bm->setSpeckleWindowSize(params.speckle_window);
    bm->setSpeckleRange(params.speckle_range);
    bm->setDisp12MaxDiff(-1);  // no left-right check (it costs a second pass)
    matcher_ = bm;
  } else {
    const int bs = params.sgbm_block_size;
    const int p1 = params.sgbm_p1 > 0 ? params.sgbm_p1 : 8 * bs * bs;
    const int p2 = params.sgbm_p2 > 0 ? params.sgbm_p2 : 32 * bs * bs;
    matcher_ = cv::StereoSGBM::create(0, params.num_disparities, bs, p1, p2, -1, params.prefilter_cap,
                                      params.uniqueness_ratio, params.speckle_window, params.speckle_range,
                                      params.sgbm_3way ? cv::StereoSGBM::MODE_SGBM_3WAY : cv::StereoSGBM::MODE_SGBM);
  }
}

void DisparityMatcher::compute(const cv::Mat& left, const cv::Mat& right, cv::Mat& disparity) {
  if (own_) {
    own_->compute(left, right, disparity);
  } else {
    matcher_->compute(left, right, disparity);
  }
}

}  // namespace evigrid
