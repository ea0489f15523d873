// Stereo image preparation: demosaic, rectify, downscale (see stereo_prepare.hpp).
#include "evigrid/stereo_prepare.hpp"

#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace evigrid {

ScaledCamera scale_camera(const StereoCamera& cam, double scale) {
  ScaledCamera s;
  s.width = static_cast<int>(std::lround(cam.width * scale));
  s.height = static_cast<int>(std::lround(cam.height * scale));
  s.f_px = cam.f_px * scale;
  // cv::resize maps pixel centres: u' + 0.5 = s·(u + 0.5).
  s.cx_px = (cam.cx_px + 0.5) * scale - 0.5;
  s.cy_px = (cam.cy_px + 0.5) * scale - 0.5;
  s.baseline_m = cam.baseline_m;
  return s;
}

RemapTables maps_from_calibration(const StereoCalibration& calib, StereoCamera& rectified) {
  const cv::Size size(calib.width, calib.height);
  cv::Mat r1, r2, p1, p2, q;
  // alpha = 0: only valid pixels in the rectified view; CALIB_ZERO_DISPARITY: same principal
  // point in both views, so disparity 0 means infinity, as the stereo model assumes.
  cv::stereoRectify(calib.k_left, calib.d_left, calib.k_right, calib.d_right, size, calib.r, calib.t,
                    r1, r2, p1, p2, q, cv::CALIB_ZERO_DISPARITY, 0.0, size);
  RemapTables maps;
  cv::initUndistortRectifyMap(calib.k_left, calib.d_left, r1, p1, size, CV_32FC1, maps.left_x, maps.left_y);
  cv::initUndistortRectifyMap(calib.k_right, calib.d_right, r2, p2, size, CV_32FC1, maps.right_x,
                              maps.right_y);
  rectified.width = calib.width;
  rectified.height = calib.height;
  rectified.f_px = p1.at<double>(0, 0);
  rectified.cx_px = p1.at<double>(0, 2);
  rectified.cy_px = p1.at<double>(1, 2);
  rectified.baseline_m = cv::norm(calib.t);
  return maps;
}

namespace {

/// Reads matrix `key` (or its alias) as CV_64F; the error names the file and the key.
cv::Mat read_matrix(const cv::FileStorage& fs, const std::string& file, const std::string& key,
                    const char* alias = nullptr) {
  cv::FileNode node = fs[key];
  std::string used = key;
  if (node.empty() && alias != nullptr && !fs[alias].empty()) {
    node = fs[alias];
    used = alias;
  }
  const auto fail = [&](const std::string& what) -> cv::Mat {
    throw std::runtime_error(file + ": " + used + ": " + what);
  };
  if (node.empty()) return fail(alias != nullptr ? std::string("missing (nor ") + alias + ")" : "missing");
  cv::Mat m;
  try {
    node >> m;
  } catch (const cv::Exception&) {
    return fail("not a matrix (expected an opencv-matrix with rows, cols, dt, data)");
  }
  if (m.empty()) return fail("not a matrix (expected an opencv-matrix with rows, cols, dt, data)");
  if (m.channels() != 1) return fail("expected a single-channel matrix");
  cv::Mat d;
  m.convertTo(d, CV_64F);
  if (!cv::checkRange(d)) return fail("non-finite value");
  return d;
}

int read_size(const cv::FileStorage& fs, const std::string& file, const std::string& key) {
  const cv::FileNode node = fs[key];
  if (node.empty()) throw std::runtime_error(file + ": " + key + ": missing");
  if (!node.isInt()) throw std::runtime_error(file + ": " + key + ": expected an integer [px]");
  const int v = static_cast<int>(node);
  if (v < 16 || v > 8192) {
    throw std::runtime_error(file + ": " + key + ": " + std::to_string(v) + " out of range [16, 8192]");
  }
  return v;
}

void check_camera_matrix(const cv::Mat& k, const std::string& file, const std::string& key, int w, int h) {
  const auto fail = [&](const std::string& what) { throw std::runtime_error(file + ": " + key + ": " + what); };
  if (k.rows != 3 || k.cols != 3) fail("expected a 3x3 camera matrix, got " + std::to_string(k.rows) + "x" + std::to_string(k.cols));
  const double fx = k.at<double>(0, 0), fy = k.at<double>(1, 1);
  const double cx = k.at<double>(0, 2), cy = k.at<double>(1, 2);
  if (!(fx > 0.0 && fy > 0.0)) fail("focal lengths (fx, fy) must be positive");
  if (k.at<double>(1, 0) != 0.0 || k.at<double>(2, 0) != 0.0 || k.at<double>(2, 1) != 0.0 ||
      k.at<double>(2, 2) != 1.0) {
    fail("not a camera matrix [fx s cx; 0 fy cy; 0 0 1]");
  }
  if (cx < 0.0 || cx > w || cy < 0.0 || cy > h) fail("principal point lies outside the image_width x image_height image");
}

void check_distortion(const cv::Mat& d, const std::string& file, const std::string& key) {
  const int n = static_cast<int>(d.total());
  if ((d.rows != 1 && d.cols != 1) || (n != 4 && n != 5 && n != 8 && n != 12 && n != 14)) {
    throw std::runtime_error(file + ": " + key + ": expected 4, 5, 8, 12 or 14 distortion coefficients in one row, got " +
                             std::to_string(d.rows) + "x" + std::to_string(d.cols));
  }
}

}  // namespace

StereoCalibration load_stereo_calibration(const std::filesystem::path& path) {
  const std::string file = path.string();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw std::runtime_error(file + ": cannot open the stereo calibration (no such file)");
  }
  cv::FileStorage fs;
  try {
    fs.open(file, cv::FileStorage::READ);
  } catch (const cv::Exception& e) {
    throw std::runtime_error(file + ": not an OpenCV FileStorage file (YAML, XML or JSON): " + e.err);
  }
  if (!fs.isOpened()) throw std::runtime_error(file + ": cannot read the stereo calibration");
  StereoCalibration c;
  c.width = read_size(fs, file, "image_width");
  c.height = read_size(fs, file, "image_height");
  c.k_left = read_matrix(fs, file, "K1", "M1");
  c.d_left = read_matrix(fs, file, "D1");
  c.k_right = read_matrix(fs, file, "K2", "M2");
  c.d_right = read_matrix(fs, file, "D2");
  c.r = read_matrix(fs, file, "R");
  c.t = read_matrix(fs, file, "T");
  check_camera_matrix(c.k_left, file, fs["K1"].empty() ? "M1" : "K1", c.width, c.height);
  check_camera_matrix(c.k_right, file, fs["K2"].empty() ? "M2" : "K2", c.width, c.height);
  check_distortion(c.d_left, file, "D1");
  check_distortion(c.d_right, file, "D2");
  c.d_left = c.d_left.reshape(1, 1);
  c.d_right = c.d_right.reshape(1, 1);
  if (c.r.total() == 3 && (c.r.rows == 1 || c.r.cols == 1)) {
    cv::Mat rot;
    cv::Rodrigues(c.r.reshape(1, 3), rot);
    c.r = rot;
  } else if (c.r.rows != 3 || c.r.cols != 3) {
    throw std::runtime_error(file + ": R: expected a 3x3 rotation matrix or a 3-vector (Rodrigues), got " +
                             std::to_string(c.r.rows) + "x" + std::to_string(c.r.cols));
  }
  // A rotation: orthonormal with determinant +1 (a calibration tool writes it to ~1e-9).
  if (cv::norm(c.r * c.r.t(), cv::Mat::eye(3, 3, CV_64F), cv::NORM_INF) > 1e-4 || cv::determinant(c.r) < 0.0) {
    throw std::runtime_error(file + ": R: not a rotation matrix (R*R^T != I or det(R) != 1)");
  }
  if (c.t.total() != 3 || (c.t.rows != 1 && c.t.cols != 1)) {
    throw std::runtime_error(file + ": T: expected 3 values (right camera from left camera) [m], got " +
                             std::to_string(c.t.rows) + "x" + std::to_string(c.t.cols));
  }
  c.t = c.t.reshape(1, 3);
  if (cv::norm(c.t) < 1e-6) throw std::runtime_error(file + ": T: zero baseline");
  return c;
}

int bayer_to_gray_code(PixelFormat format) {
  switch (format) {
    case PixelFormat::kMono8: return -1;
    case PixelFormat::kBayerGB8: return cv::COLOR_BayerGR2GRAY;  // row 0 G B, row 1 R G
    case PixelFormat::kBayerGR8: return cv::COLOR_BayerGB2GRAY;  // row 0 G R, row 1 B G
    case PixelFormat::kBayerRG8: return cv::COLOR_BayerBG2GRAY;  // row 0 R G, row 1 G B
    case PixelFormat::kBayerBG8: return cv::COLOR_BayerRG2GRAY;  // row 0 B G, row 1 G R
  }
  return -1;
}

int bayer_to_bgr_code(PixelFormat format) {
  switch (format) {
    case PixelFormat::kMono8: return cv::COLOR_GRAY2BGR;
    case PixelFormat::kBayerGB8: return cv::COLOR_BayerGR2BGR;
    case PixelFormat::kBayerGR8: return cv::COLOR_BayerGB2BGR;
    case PixelFormat::kBayerRG8: return cv::COLOR_BayerBG2BGR;
    case PixelFormat::kBayerBG8: return cv::COLOR_BayerRG2BGR;
  }
  return cv::COLOR_GRAY2BGR;
}

bool bayer_red_site(PixelFormat format, int& r_row, int& r_col) {
  switch (format) {
    case PixelFormat::kMono8: return false;
    case PixelFormat::kBayerGB8: r_row = 1; r_col = 0; return true;  // G B / R G
    case PixelFormat::kBayerGR8: r_row = 0; r_col = 1; return true;  // G R / B G
    case PixelFormat::kBayerRG8: r_row = 0; r_col = 0; return true;  // R G / G B
    case PixelFormat::kBayerBG8: r_row = 1; r_col = 1; return true;  // B G / G R
  }
  return false;
}

PixelFormat resolve_pattern(BayerPattern pattern, PixelFormat message_format) {
  switch (pattern) {
    case BayerPattern::kFromMessage: return message_format;
    case BayerPattern::kMono: return PixelFormat::kMono8;
    case BayerPattern::kGBRG: return PixelFormat::kBayerGB8;
    case BayerPattern::kGRBG: return PixelFormat::kBayerGR8;
    case BayerPattern::kRGGB: return PixelFormat::kBayerRG8;
    case BayerPattern::kBGGR: return PixelFormat::kBayerBG8;
  }
  return message_format;
}

namespace {
void half_box(const cv::Mat& src, cv::Mat& dst) {
  for (int r = 0; r < dst.rows; ++r) {
    const auto* a = src.ptr<std::uint8_t>(2 * r);
    const auto* b = src.ptr<std::uint8_t>(2 * r + 1);
    auto* o = dst.ptr<std::uint8_t>(r);
    for (int c = 0; c < dst.cols; ++c) {
      const int s = a[2 * c] + a[2 * c + 1] + b[2 * c] + b[2 * c + 1];
      o[c] = static_cast<std::uint8_t>((s + 2) >> 2);
    }
  }
}
// One grey pixel per 2×2 Bayer cell (the input at half resolution in one pass): Y = 0.299·R +
// 0.587·G + 0.114·B with G the mean of the cell's two greens, in 8-bit fixed point (77, 75 + 75,
// 29; sum 256). `r_row`/`r_col` locate the red site in the cell, blue is the opposite corner. The
// pixel sits at the cell centre, where the 2×2 box of a full demosaic puts it (scale_camera).
void bayer_cells_to_grey(const cv::Mat& src, cv::Mat& dst, int r_row, int r_col) {
  const int b_row = 1 - r_row;
  const int b_col = 1 - r_col;
  for (int r = 0; r < dst.rows; ++r) {
    const std::uint8_t* rows[2] = {src.ptr<std::uint8_t>(2 * r), src.ptr<std::uint8_t>(2 * r + 1)};
    const std::uint8_t* red = rows[r_row] + r_col;
    const std::uint8_t* blue = rows[b_row] + b_col;
    const std::uint8_t* g1 = rows[r_row] + b_col;  // the greens share a row with red or blue
    const std::uint8_t* g2 = rows[b_row] + r_col;
    auto* o = dst.ptr<std::uint8_t>(r);
    for (int c = 0; c < dst.cols; ++c) {
      const int k = 2 * c;
      const int y = 77 * red[k] + 75 * (g1[k] + g2[k]) + 29 * blue[k];
      o[c] = static_cast<std::uint8_t>((y + 128) >> 8);
    }
  }
}

}  // namespace

bool ImagePreparer::uses_cell_demosaic() const {
  // Only without rectification maps (they are at the input resolution, applied after a full
  // demosaic) and when the processing image is exactly half the input.
  const bool maps = params_.rectification == Rectification::kMaps && !maps_.empty();
  return !maps && 2 * scaled_.width == camera_.width && 2 * scaled_.height == camera_.height;
}

ImagePreparer::ImagePreparer(const StereoCamera& camera, const ImagePrepParams& params, RemapTables maps)
    : camera_(camera), params_(params), maps_(std::move(maps)), scaled_(scale_camera(camera, params.scale)) {
  // Warm-up: allocate every buffer once so that the first frame does not.
  const cv::Size full(camera.width, camera.height);
  grey_left_.create(full, CV_8UC1);
  grey_right_.create(full, CV_8UC1);
  if (params_.rectification == Rectification::kMaps && !maps_.empty()) {
    rect_left_.create(full, CV_8UC1);
    rect_right_.create(full, CV_8UC1);
    // Fixed-point maps (CV_16SC2 + interpolation table): OpenCV's fast remap path, and exact to
    // 1/32 px, far below the matcher's resolution.
    cv::convertMaps(maps_.left_x, maps_.left_y, fixed_left_xy_, fixed_left_frac_, CV_16SC2);
    cv::convertMaps(maps_.right_x, maps_.right_y, fixed_right_xy_, fixed_right_frac_, CV_16SC2);
  }
  small_left_.create(scaled_.height, scaled_.width, CV_8UC1);
  small_right_.create(scaled_.height, scaled_.width, CV_8UC1);
}

PrepStatus ImagePreparer::demosaic(const cv::Mat& left_raw, const cv::Mat& right_raw, PixelFormat format) {
  if (left_raw.empty() || right_raw.empty()) return PrepStatus::kEmptyImage;
  if (left_raw.type() != CV_8UC1 || right_raw.type() != CV_8UC1) return PrepStatus::kWrongPixelType;
  if (left_raw.cols != camera_.width || left_raw.rows != camera_.height || right_raw.size() != left_raw.size()) {
    return PrepStatus::kWrongImageSize;
  }
  const PixelFormat pattern = resolve_pattern(params_.pattern, format);
  int r_row = 0;
  int r_col = 0;
  if (uses_cell_demosaic() && bayer_red_site(pattern, r_row, r_col)) {
    // Straight to the processing resolution: no full-size demosaic, no downscale.
    bayer_cells_to_grey(left_raw, small_left_, r_row, r_col);
    bayer_cells_to_grey(right_raw, small_right_, r_row, r_col);
    stage_left_ = &small_left_;
    stage_right_ = &small_right_;
    return PrepStatus::kOk;
  }
  const int code = bayer_to_gray_code(pattern);
  if (code < 0) {
    // Mono: no copy, the next stage reads the input (valid for the duration of prepare()).
    stage_left_ = &left_raw;
    stage_right_ = &right_raw;
  } else {
    cv::cvtColor(left_raw, grey_left_, code);
    cv::cvtColor(right_raw, grey_right_, code);
    stage_left_ = &grey_left_;
    stage_right_ = &grey_right_;
  }
  return PrepStatus::kOk;
}

void ImagePreparer::rectify() {
  if (params_.rectification != Rectification::kMaps || maps_.empty()) return;
  // Bilinear sampling at the LUT / calibration coordinates (robotcar-format.md: demosaic first).
  cv::remap(*stage_left_, rect_left_, fixed_left_xy_, fixed_left_frac_, cv::INTER_LINEAR, cv::BORDER_CONSTANT);
  cv::remap(*stage_right_, rect_right_, fixed_right_xy_, fixed_right_frac_, cv::INTER_LINEAR, cv::BORDER_CONSTANT);
  stage_left_ = &rect_left_;
  stage_right_ = &rect_right_;
}

void ImagePreparer::downscale() {
  if (stage_left_ == &small_left_) return;  // the cell demosaic wrote the processing image already
  const cv::Size size(scaled_.width, scaled_.height);
  if (stage_left_->size() == size) {
    stage_left_->copyTo(small_left_);
    stage_right_->copyTo(small_right_);
  } else if (stage_left_->cols == 2 * size.width && stage_left_->rows == 2 * size.height) {
    // Exactly half (the default): a 2×2 box average, what INTER_AREA computes there, without
    // cv::resize's per-call tables (no allocation) and faster.
    half_box(*stage_left_, small_left_);
    half_box(*stage_right_, small_right_);
  } else {
    // INTER_AREA averages the source pixels (no aliasing for the block matcher); at exactly half
    // size it is a 2×2 box filter.
    cv::resize(*stage_left_, small_left_, size, 0.0, 0.0, cv::INTER_AREA);
    cv::resize(*stage_right_, small_right_, size, 0.0, 0.0, cv::INTER_AREA);
  }
}

PrepStatus ImagePreparer::prepare(const cv::Mat& left_raw, const cv::Mat& right_raw, PixelFormat format) {
  const PrepStatus s = demosaic(left_raw, right_raw, format);
  if (s != PrepStatus::kOk) return s;
  rectify();
  downscale();
  stage_left_ = &grey_left_;  // never keep a pointer to the caller's image
  stage_right_ = &grey_right_;
  return PrepStatus::kOk;
}

}  // namespace evigrid
