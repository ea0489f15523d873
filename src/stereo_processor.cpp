// The stereo chain over a preallocated workspace (see stereo_processor.hpp).
#include "evigrid/stereo_processor.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "evigrid/sensor_fusion.hpp"

namespace evigrid {

std::string_view to_string(StereoStatus s) {
  switch (s) {
    case StereoStatus::kOk: return "ok";
    case StereoStatus::kEmptyImage: return "empty image";
    case StereoStatus::kWrongImageSize: return "wrong image size";
    case StereoStatus::kWrongPixelType: return "wrong pixel type";
    case StereoStatus::kNoTexture: return "no texture";
    case StereoStatus::kNoValidDisparity: return "no valid disparity";
  }
  return "unknown";
}

StereoProcessor::StereoProcessor(const StereoParams& params, RemapTables maps)
    : params_(params), preparer_(params.camera, params.image, std::move(maps)), matcher_(params.disparity) {
  // Warm-up: every per-frame buffer at its final size.
  const ScaledCamera& cam = preparer_.processing_camera();
  const int nd = params.disparity.num_disparities;
  disparity_.create(cam.height, cam.width, CV_16SC1);
  vdisp_.create(cam.height, nd, CV_32SC1);
  ground_mask_.create(cam.height, cam.width, CV_8UC1);
  obstacle_mask_.create(cam.height, cam.width, CV_8UC1);
  ucount_.create(nd, cam.width, CV_32SC1);
  usum_.create(nd, cam.width, CV_32FC1);
  uband_.create(nd, cam.width, CV_32SC1);
  urun_.create(nd, cam.width, CV_32SC1);
  if (params.model.see_through_slices > 0) {
    uslice_.assign(static_cast<std::size_t>(nd) * static_cast<std::size_t>(cam.width) *
                       static_cast<std::size_t>(params.model.see_through_slices),
                   0);
  }
  ground_ = ground_line_from_mounting(cam, params.camera.nominal_height_m, params.camera.nominal_pitch_rad);
}

int StereoProcessor::row_begin() const {
  return roi_rows(params_.model.roi_top_frac, params_.model.roi_bottom_frac, processing_camera().height).begin;
}
int StereoProcessor::row_end() const {
  return roi_rows(params_.model.roi_top_frac, params_.model.roi_bottom_frac, processing_camera().height).end;
}

StereoStatus StereoProcessor::prepare(const cv::Mat& left_raw, const cv::Mat& right_raw, PixelFormat format) {
  switch (preparer_.prepare(left_raw, right_raw, format)) {
    case PrepStatus::kOk: break;
    case PrepStatus::kEmptyImage: return StereoStatus::kEmptyImage;
    case PrepStatus::kWrongImageSize: return StereoStatus::kWrongImageSize;
    case PrepStatus::kWrongPixelType: return StereoStatus::kWrongPixelType;
  }
  cv::Scalar mean, stddev;
  cv::meanStdDev(preparer_.left(), mean, stddev);
  if (stddev[0] < params_.model.min_texture_stddev) return StereoStatus::kNoTexture;
  return StereoStatus::kOk;
}

StereoStatus StereoProcessor::compute_disparity() {
  matcher_.compute(preparer_.left(), preparer_.right(), disparity_);
  valid_disparities_ = compute_v_disparity(disparity_, params_.disparity.num_disparities, vdisp_);
  const double total = static_cast<double>(disparity_.rows) * disparity_.cols;
  if (valid_disparities_ < params_.model.min_valid_fraction * total || valid_disparities_ == 0) {
    return StereoStatus::kNoValidDisparity;
  }
  return StereoStatus::kOk;
}

const GroundLine& StereoProcessor::estimate_ground() {
  ground_ = fit_ground_line(vdisp_, processing_camera(), params_.camera, params_.model, row_begin(), row_end());
  return ground_;
}

int StereoProcessor::detect_obstacles() {
  return classify_and_u_disparity(disparity_, ground_, params_.model, params_.disparity.num_disparities, row_begin(),
                                  row_end(), ground_mask_, obstacle_mask_, ucount_, usum_, &uband_,
                                  processing_camera().f_px * processing_camera().baseline_m, uslice_);
}

int StereoProcessor::project(EvidenceGrid& sg) {
  const std::size_t n = sg.cells();
  if (c_total_.size() != n) {  // only when the grid geometry changes
    c_total_.resize(n);
    c_band_.resize(n);
    hidden_.resize(n);
    in_view_.resize(n);
    free_.resize(n);
    const auto slices = static_cast<std::size_t>(std::max(params_.model.see_through_slices, 0));
    c_slice_.resize(slices * n);
    see_through_.resize(slices * n);
    stereo_view_mask(processing_camera(), params_.camera.camera_to_vehicle, params_.model, sg.geometry(), in_view_);
  }
  std::fill(c_total_.begin(), c_total_.end(), 0.0F);
  std::fill(c_band_.begin(), c_band_.end(), 0.0F);
  const int cells = project_u_disparity(ucount_, usum_, processing_camera(), params_.camera.camera_to_vehicle,
                                        params_.model, sg.geometry(), c_total_, &uband_, c_band_, uslice_, c_slice_);
  if (params_.model.see_through_slices > 0) {
    stereo_see_through(disparity_, ground_, processing_camera(), params_.camera.camera_to_vehicle, params_.model,
                       sg.geometry(), row_begin(), row_end(), see_columns_, see_through_);
    discount_seen_through(c_slice_, see_through_, params_.model, c_total_, c_band_);
  }
  std::span<const float> free_mass;
  if (params_.model.free_space) {
    // A bin of a merged U-disparity cell is an obstacle bin for the free space too.
    const bool merged = params_.model.udisp_merge_px > 0.0;
    if (merged) u_disparity_run_counts(ucount_, usum_, params_.model, urun_);
    stereo_free_space(disparity_, ground_, merged ? urun_ : ucount_, processing_camera(), params_.camera.camera_to_vehicle,
                      params_.model, sg.geometry(), row_begin(), row_end(), free_columns_, free_);
    free_mass = free_;
  }
  occupied_cells_ = fill_stereo_grid(c_total_, params_.model, sg, c_band_, hidden_, free_mass);
  for (std::size_t i = 0; i < n; ++i) {
    if (in_view_[i] == 0) hidden_[i] = kOutOfStereoView;
  }
  return cells;
}

StereoFrameStats StereoProcessor::process(const StereoPair& pair, EvidenceGrid& sg) {
  StereoFrameStats st;
  st.status = prepare(pair.left, pair.right, pair.format);
  if (st.status == StereoStatus::kOk) st.status = compute_disparity();
  st.valid_disparities = valid_disparities_;
  if (st.status != StereoStatus::kOk) {
    sg.reset_vacuous();
    // Clear the step outputs so that debug images never show a previous frame.
    disparity_ = cv::Scalar(-kDisparityScale);
    vdisp_ = cv::Scalar(0);
    ground_mask_ = cv::Scalar(0);
    obstacle_mask_ = cv::Scalar(0);
    ucount_ = cv::Scalar(0);
    uband_ = cv::Scalar(0);
    std::fill(hidden_.begin(), hidden_.end(), kOutOfStereoView);  // a skipped frame looked at nothing
    return st;
  }
  st.ground = estimate_ground();
  st.obstacle_pixels = detect_obstacles();
  st.udisp_cells = project(sg);
  st.occupied_cells = occupied_cells_;
  return st;
}

namespace {

cv::Mat colour_disparity(const cv::Mat& disp16, const cv::Mat& mask, int num_disparities) {
  cv::Mat d8;
  disp16.convertTo(d8, CV_8U, 255.0 / (num_disparities * kDisparityScale));
  cv::Mat colour;
  cv::applyColorMap(d8, colour, cv::COLORMAP_JET);
  cv::Mat valid = disp16 > 0;
  if (!mask.empty()) valid &= mask;
  cv::Mat out(disp16.size(), CV_8UC3, cv::Scalar::all(0));
  colour.copyTo(out, valid);
  return out;
}

cv::Mat log_histogram(const cv::Mat& counts) {
  cv::Mat f;
  counts.convertTo(f, CV_32F);
  f += 1.0F;
  cv::log(f, f);
  double mx = 0;
  cv::minMaxLoc(f, nullptr, &mx);
  cv::Mat g;
  f.convertTo(g, CV_8U, mx > 0 ? 255.0 / mx : 0.0);
  cv::Mat bgr;
  cv::cvtColor(g, bgr, cv::COLOR_GRAY2BGR);
  return bgr;
}

}  // namespace

StereoDebugImages StereoProcessor::debug_images() const {
  StereoDebugImages im;
  const int nd = params_.disparity.num_disparities;
  im.left = preparer_.left().clone();
  im.disparity = colour_disparity(disparity_, {}, nd);
  im.ground = colour_disparity(disparity_, ground_mask_, nd);
  im.obstacles = colour_disparity(disparity_, obstacle_mask_, nd);

  // V-disparity, widened ×4, with the ground line used for this frame (red fitted, orange nominal).
  constexpr int kZoom = 4;
  cv::Mat v = log_histogram(vdisp_);
  cv::resize(v, im.v_disparity, cv::Size(v.cols * kZoom, v.rows), 0, 0, cv::INTER_NEAREST);
  const cv::Scalar line_colour = ground_.source == GroundSource::kFitted ? cv::Scalar(0, 0, 255) : cv::Scalar(0, 128, 255);
  for (int r = 0; r < im.v_disparity.rows; ++r) {
    const double d = ground_.disparity_at(r);
    const int x = static_cast<int>(std::lround((d + 0.5) * kZoom));
    if (x >= 0 && x < im.v_disparity.cols) im.v_disparity.at<cv::Vec3b>(r, x) = cv::Vec3b(
        static_cast<std::uint8_t>(line_colour[0]), static_cast<std::uint8_t>(line_colour[1]),
        static_cast<std::uint8_t>(line_colour[2]));
  }
  // U-disparity, heightened ×4, the kept cells (over the count threshold) in red.
  cv::Mat u = log_histogram(ucount_);
  cv::Mat kept = ucount_ >= params_.model.udisp_min_count;
  u.setTo(cv::Scalar(0, 0, 255), kept);
  cv::resize(u, im.u_disparity, cv::Size(u.cols, u.rows * kZoom), 0, 0, cv::INTER_NEAREST);

  // The seed's Fig. 3: image, ground disparity, obstacle disparity with V-disparity on the right
  // and U-disparity below.
  const int w = im.left.cols, h = im.left.rows;
  im.figure = cv::Mat(3 * h + im.u_disparity.rows, w + im.v_disparity.cols, CV_8UC3, cv::Scalar::all(0));
  cv::Mat left_bgr;
  cv::cvtColor(im.left, left_bgr, cv::COLOR_GRAY2BGR);
  left_bgr.copyTo(im.figure(cv::Rect(0, 0, w, h)));
  im.ground.copyTo(im.figure(cv::Rect(0, h, w, h)));
  im.obstacles.copyTo(im.figure(cv::Rect(0, 2 * h, w, h)));
  im.v_disparity.copyTo(im.figure(cv::Rect(w, 2 * h, im.v_disparity.cols, h)));
  im.u_disparity.copyTo(im.figure(cv::Rect(0, 3 * h, w, im.u_disparity.rows)));
  return im;
}

}  // namespace evigrid
