// The stereo chain as one recipe of named steps — prepare → disparity → ground → obstacles →
// projection → SG — over a workspace allocated at construction, so that processing a frame
// allocates nothing after the first. One processor per concurrent frame (it holds the buffers);
// no threads, no I/O, no logging: the status says why a frame was skipped, the caller counts it.
#pragma once

#include <cstdint>
#include <string_view>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "evigrid/grid.hpp"
#include "evigrid/messages.hpp"
#include "evigrid/stereo_disparity.hpp"
#include "evigrid/stereo_model.hpp"
#include "evigrid/stereo_params.hpp"
#include "evigrid/stereo_prepare.hpp"

namespace evigrid {

/// Outcome of one frame. Anything but kOk leaves SG vacuous (a skipped frame adds no evidence).
enum class StereoStatus : std::uint8_t {
  kOk,
  kEmptyImage,         // a missing image
  kWrongImageSize,     // left/right differ from the configured camera size
  kWrongPixelType,     // not 8-bit single channel
  kNoTexture,          // the left image is flat: nothing to match
  kNoValidDisparity,   // too few valid disparities to model anything
};
inline constexpr int kStereoStatusCount = 6;
std::string_view to_string(StereoStatus s);

/// What a frame produced, for counters, logs and tests.
struct StereoFrameStats {
  StereoStatus status = StereoStatus::kOk;
  GroundLine ground;          // source kNominal: no ground found, the nominal mounting used
  int valid_disparities = 0;  // pixels with a usable disparity
  int obstacle_pixels = 0;
  int udisp_cells = 0;        // U-disparity cells over the count threshold, projected
  int occupied_cells = 0;     // SG cells with m(O) > 0
};

/// Debug and README pictures (the seed's Fig. 3). Rendered on request: these allocate.
struct StereoDebugImages {
  cv::Mat left;          // processing-resolution grey input, CV_8UC1
  cv::Mat disparity;     // colour-mapped disparity, invalid black, CV_8UC3
  cv::Mat ground;        // ground pixels' disparity, CV_8UC3
  cv::Mat obstacles;     // obstacle pixels' disparity, CV_8UC3
  cv::Mat v_disparity;   // rows × disparities, log-scaled counts, fitted ground line in red, CV_8UC3
  cv::Mat u_disparity;   // disparities × columns, log-scaled, kept cells in red, CV_8UC3
  cv::Mat figure;        // the seed's Fig. 3 layout: image / ground / obstacles + V right + U below
};

class StereoProcessor {
 public:
  explicit StereoProcessor(const StereoParams& params, RemapTables maps = {});

  /// The whole chain. sg's geometry is the local grid (vehicle frame); it is overwritten.
  StereoFrameStats process(const StereoPair& pair, EvidenceGrid& sg);

  // The steps alone, in order (benchmarks and tests); each reads what the previous left.
  StereoStatus prepare(const cv::Mat& left_raw, const cv::Mat& right_raw, PixelFormat format);
  StereoStatus compute_disparity();
  const GroundLine& estimate_ground();
  int detect_obstacles();
  int project(EvidenceGrid& sg);

  [[nodiscard]] StereoDebugImages debug_images() const;
  [[nodiscard]] const ScaledCamera& processing_camera() const { return preparer_.processing_camera(); }
  [[nodiscard]] const StereoParams& params() const { return params_; }
  [[nodiscard]] const cv::Mat& disparity16() const { return disparity_; }
  [[nodiscard]] const cv::Mat& v_disparity() const { return vdisp_; }
  [[nodiscard]] const cv::Mat& u_count() const { return ucount_; }
  [[nodiscard]] const cv::Mat& obstacle_mask() const { return obstacle_mask_; }
  [[nodiscard]] const cv::Mat& ground_mask() const { return ground_mask_; }
  [[nodiscard]] const GroundLine& ground() const { return ground_; }
  [[nodiscard]] std::span<const float> c_total() const { return c_total_; }
  /// Of the last project(): per SG cell, the part of C_total from obstacle pixels inside the laser
  /// band, and m(O) where the cell is hidden from the laser, 0 elsewhere in the camera's view and
  /// kOutOfStereoView outside it (stereo_view_mask(); sensor_fusion.hpp).
  [[nodiscard]] std::span<const float> c_band() const { return c_band_; }
  [[nodiscard]] std::span<const float> hidden() const { return hidden_; }

 private:
  [[nodiscard]] int row_begin() const;
  [[nodiscard]] int row_end() const;

  StereoParams params_;
  ImagePreparer preparer_;
  DisparityMatcher matcher_;
  cv::Mat disparity_;                      // CV_16S, OpenCV fixed point
  cv::Mat vdisp_;                          // CV_32S rows × disparities
  cv::Mat ground_mask_, obstacle_mask_;    // CV_8U
  cv::Mat ucount_, usum_;                  // CV_32S / CV_32F disparities × columns
  cv::Mat uband_;                          // CV_32S disparities × columns: in-band obstacle pixels
  cv::Mat urun_;                           // CV_32S: u_disparity_run_counts() (free space with merged bins)
  std::vector<float> c_total_;             // per SG cell, resized only when the grid changes
  std::vector<float> c_band_, hidden_;     // likewise
  std::vector<std::uint8_t> in_view_;      // likewise: stereo_view_mask() of the grid
  std::vector<float> free_;                // likewise: stereo_free_space() (model.free_space)
  cv::Mat free_columns_;                   // its scratch: the disparities column by column
  // model.see_through_slices: per-slice U-disparity counts (sized at construction), per-slice
  // evidence and see-through shares (per SG cell, like c_total_), stereo_see_through()'s scratch.
  std::vector<std::int32_t> uslice_;
  std::vector<float> c_slice_, see_through_;
  std::vector<std::int32_t> see_columns_;
  GroundLine ground_;
  int valid_disparities_ = 0;
  int occupied_cells_ = 0;
};

}  // namespace evigrid
