// Frame images, the video and the final map images (see frame_images.hpp).
#include "tools/output/frame_images.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <string>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <spdlog/spdlog.h>

#include "evigrid/stereo_prepare.hpp"
#include "tools/output/render.hpp"

namespace evigrid::output {

namespace {

constexpr int kLabelPx = 18;  // caption strip above the panels
// Captions as std::string once: cv::putText takes a const std::string&, and one built from a
// literal per image allocates when it is longer than the small-string buffer.
const std::string kCameraLabel = "camera";
const std::string kLaserLabel = "laser LG";
const std::string kStereoLabel = "stereo SG";
const std::string kFusedLabel = "fused FG";
const std::string kLifelongLabel = "life-long (north up)";

// Copies `src` into `dst` at column `x0` below the caption strip and writes `label` above it.
void place_panel(const cv::Mat& src, cv::Mat& dst, int x0, const std::string& label) {
  src.copyTo(dst(cv::Rect(x0, kLabelPx, src.cols, src.rows)));
  cv::putText(dst, label, cv::Point(x0 + 4, kLabelPx - 5), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(255, 255, 255), 1,
              cv::LINE_AA);
}

void write_png(const std::string& file, const cv::Mat& image) {
  if (!cv::imwrite(file, image)) spdlog::warn("could not write {}", file);
}

}  // namespace

FrameImageSink::FrameImageSink(const pipeline::CoreMapStage& map, const OutputConfig& config,
                               const std::filesystem::path& out_dir)
    : map_(map), config_(config), out_dir_(out_dir) {
  trajectory_.reserve(1 << 16);
  if (config_.every_n_frames > 0) std::filesystem::create_directories(out_dir_ / "frames");
  // "OUT/frames/" once; each image appends its name within the reserved capacity (no allocation).
  frame_path_ = (out_dir_ / "frames" / "").string();
  frame_dir_chars_ = frame_path_.size();
  frame_path_.reserve(frame_dir_chars_ + 64);
}

void FrameImageSink::on_frame(const pipeline::FrameUnit& unit) {
  const Pose2 now = to_pose2(unit.reference_pose);
  if (trajectory_.size() < 2 || std::hypot(now.x_m - trajectory_[trajectory_.size() - 2].x_m,
                                           now.y_m - trajectory_[trajectory_.size() - 2].y_m) >= kTrajectoryStepM) {
    trajectory_.push_back(now);
  } else {
    trajectory_.back() = now;
  }
  const std::uint64_t n = units_++;
  if (config_.every_n_frames <= 0 || n % static_cast<std::uint64_t>(config_.every_n_frames) != 0) return;
  render(unit);
}

void FrameImageSink::render(const pipeline::FrameUnit& unit) {
  const int h = config_.panel_px;
  const GridGeometry& g = unit.fused_grid.geometry();
  // A local grid is drawn forward up: its x (rows of the picture) along the height.
  const int grid_w = std::max(1, static_cast<int>(std::lround(static_cast<double>(h) * g.height / g.width)));
  const int camera_w = config_.side_by_side ? h * 4 / 3 : 0;
  const int total_w = camera_w + 3 * grid_w + h;
  composite_.create(h + kLabelPx, total_w, CV_8UC3);
  composite_.setTo(cv::Scalar(40, 40, 40));

  int x0 = 0;
  if (config_.side_by_side) {
    cv::Mat cam = composite_(cv::Rect(0, kLabelPx, camera_w, h));
    if (unit.has_stereo && unit.stereo != nullptr && !unit.stereo->left.empty()) {
      const cv::Mat& left = unit.stereo->left;
      if (unit.stereo->format == PixelFormat::kMono8) cv::cvtColor(left, camera_bgr_, cv::COLOR_GRAY2BGR);
      else cv::cvtColor(left, camera_bgr_, bayer_to_bgr_code(unit.stereo->format));
      cv::resize(camera_bgr_, cam, cam.size(), 0, 0, cv::INTER_AREA);
    } else {
      cam.setTo(cv::Scalar(0, 0, 0));
    }
    cv::putText(composite_, kCameraLabel, cv::Point(4, kLabelPx - 5), cv::FONT_HERSHEY_SIMPLEX, 0.45,
                cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
    x0 = camera_w;
  }
  const std::array<std::pair<const EvidenceGrid*, const std::string*>, 3> grids{{
      {&unit.laser_grid, &kLaserLabel}, {&unit.stereo_grid, &kStereoLabel}, {&unit.fused_grid, &kFusedLabel}}};
  for (const auto& [grid, label] : grids) {
    render_local_grid(*grid, grid_);
    cv::resize(grid_, panel_, cv::Size(grid_w, h), 0, 0, cv::INTER_NEAREST);
    place_panel(panel_, composite_, x0, *label);
    x0 += grid_w;
  }
  const GlobalMapParams& tiling = map_.map().params();
  const Pose2 here = trajectory_.back();
  const WorldWindow w = window_around(tiling, here.x_m, here.y_m, config_.window_half_extent_m);
  render_lifelong(map_.lifelong_layer(), map_.params().lifelong, w, window_);
  cv::resize(window_, window_panel_, cv::Size(h, h), 0, 0, cv::INTER_NEAREST);
  draw_trajectory(window_panel_, tiling, w, trajectory_, 2);
  place_panel(window_panel_, composite_, x0, kLifelongLabel);

  char name[40];
  const int len = std::snprintf(name, sizeof name, "frame_%06llu.png", static_cast<unsigned long long>(unit.seq));
  frame_path_.resize(frame_dir_chars_);
  frame_path_.append(name, static_cast<std::size_t>(std::max(0, len)));
  write_png(frame_path_, composite_);
  ++images_written_;

  if (config_.video && !video_failed_) {
    if (!video_.isOpened()) {
      const auto file = out_dir_ / "drive.avi";
      video_.open(file.string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), config_.video_fps, composite_.size());
      if (!video_.isOpened()) {
        spdlog::warn("could not open {} for writing (MJPG): no video", file.string());
        video_failed_ = true;
        return;
      }
    }
    video_.write(composite_);
  }
}

void FrameImageSink::on_finish() {
  if (video_.isOpened()) video_.release();
  const GlobalMap& map = map_.map();
  if (map.tile_count() == 0) return;
  const WorldWindow w = window_of_map(map);
  render_lifelong(map_.lifelong_layer(), map_.params().lifelong, w, final_);
  draw_trajectory(final_, map.params(), w, trajectory_, 1);
  write_png((out_dir_ / "map_lifelong.png").string(), final_);
  render_global_masses(map, MapLayer::kFused, w, final_);
  draw_trajectory(final_, map.params(), w, trajectory_, 1);
  write_png((out_dir_ / "map_fused.png").string(), final_);
}

}  // namespace evigrid::output
