// Stereo image preparation: demosaic raw Bayer to grey, rectify (a RobotCar distortion LUT or
// OpenCV calibration maps; identity for images already rectified), downscale to the processing
// resolution. Buffers live in the preparer, so after the first frame nothing is allocated.
#pragma once

#include <filesystem>

#include <opencv2/core/mat.hpp>

#include "evigrid/messages.hpp"
#include "evigrid/stereo_params.hpp"

namespace evigrid {

/// Remap tables at the input resolution (CV_32FC1 source column x and row y for every output
/// pixel), one pair per camera. Empty when the images are already rectified.
struct RemapTables {
  cv::Mat left_x, left_y, right_x, right_y;
  [[nodiscard]] bool empty() const { return left_x.empty(); }
};

/// Live cameras: OpenCV calibration (per-camera intrinsics and distortion, right-from-left R, T)
/// → rectification maps and the rectified camera (shared f, principal point, baseline = |T|).
struct StereoCalibration {
  int width = 0, height = 0;
  cv::Mat k_left, d_left, k_right, d_right;  // 3×3, 1×N (CV_64F)
  cv::Mat r, t;                              // 3×3, 3×1: right camera from left camera
};
/// cv::stereoRectify + cv::initUndistortRectifyMap, once (start-up). `rectified` gets the shared
/// focal length, principal point and baseline of the rectified pair at the calibration size.
RemapTables maps_from_calibration(const StereoCalibration& calib, StereoCamera& rectified);
/// Explicit load function: an OpenCV FileStorage file (.yaml/.yml, .xml or .json) holding
///   image_width, image_height       the calibrated image size [px]
///   K1, D1, K2, D2                  left/right camera matrix (3×3) and distortion (4, 5, 8, 12
///                                   or 14 coefficients); M1/M2 (OpenCV's stereo_calib sample)
///                                   are accepted for K1/K2
///   R, T                            right camera from left camera: X_right = R·X_left + T; R as
///                                   a 3×3 rotation matrix or a 3-vector (Rodrigues), T [m]
/// Throws std::runtime_error "<file>: <key>: <what is wrong>" when the file cannot be read or
/// parsed, a key is missing, a matrix has the wrong shape or a non-finite value, K is not a
/// camera matrix, R is not a rotation or T is zero.
StereoCalibration load_stereo_calibration(const std::filesystem::path& file);

/// OpenCV colour-conversion code turning `format` into grey (-1 for mono, which needs none).
/// OpenCV names a Bayer pattern by the 2nd and 3rd pixel of its 2nd row: GBRG → BayerGR.
int bayer_to_gray_code(PixelFormat format);
/// The same pattern to BGR (for debug images and the demosaic test).
int bayer_to_bgr_code(PixelFormat format);
/// Row and column (0 or 1) of the red site in a 2×2 Bayer cell of `format`; blue sits diagonally
/// opposite, green on the other two. False for mono.
bool bayer_red_site(PixelFormat format, int& r_row, int& r_col);
/// The pixel format a configured pattern means for a frame of `message_format`.
PixelFormat resolve_pattern(BayerPattern pattern, PixelFormat message_format);

enum class PrepStatus : std::uint8_t { kOk, kEmptyImage, kWrongImageSize, kWrongPixelType };

class ImagePreparer {
 public:
  ImagePreparer(const StereoCamera& camera, const ImagePrepParams& params, RemapTables maps = {});

  /// Demosaic → rectify → downscale, into left()/right() at the processing resolution. A Bayer
  /// input exactly twice the processing size, without rectification maps, takes the cell path:
  /// each 2×2 Bayer cell becomes one grey pixel (BT.601 weights, the two greens averaged) straight
  /// at the processing resolution, ~10× cheaper than a full demosaic and a 2×2 box downscale, and
  /// the same geometry (the pixel at the cell centre). Any other case (scale 1, other scales,
  /// rectification maps, mono input) takes the full path: cv::cvtColor demosaic, remap, resize.
  PrepStatus prepare(const cv::Mat& left_raw, const cv::Mat& right_raw, PixelFormat format);

  // The stages alone (bench): each reads the previous stage's buffer (with mono input, the
  // caller's image, which must stay alive until downscale()).
  PrepStatus demosaic(const cv::Mat& left_raw, const cv::Mat& right_raw, PixelFormat format);
  void rectify();
  void downscale();

  [[nodiscard]] const cv::Mat& left() const { return small_left_; }
  [[nodiscard]] const cv::Mat& right() const { return small_right_; }
  [[nodiscard]] const ScaledCamera& processing_camera() const { return scaled_; }
  /// True when a Bayer frame takes the cell path (see prepare()).
  [[nodiscard]] bool uses_cell_demosaic() const;

 private:
  StereoCamera camera_;
  ImagePrepParams params_;
  RemapTables maps_;
  cv::Mat fixed_left_xy_, fixed_left_frac_, fixed_right_xy_, fixed_right_frac_;
  ScaledCamera scaled_;
  cv::Mat grey_left_, grey_right_;    // after demosaic, input resolution
  cv::Mat rect_left_, rect_right_;    // after rectification
  cv::Mat small_left_, small_right_;  // processing resolution
  const cv::Mat* stage_left_ = &grey_left_;  // output of the last stage run
  const cv::Mat* stage_right_ = &grey_right_;
};

}  // namespace evigrid
