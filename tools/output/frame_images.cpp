// Frame images, the video and the final map images (see frame_images.hpp).
#include "tools/output/frame_images.hpp"

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include <opencv2/imgproc.hpp>
#include <spdlog/spdlog.h>

#include "drivers/common/png_encode.hpp"
#include "evigrid/stereo_prepare.hpp"
#include "tools/output/map_writer.hpp"
#include "tools/output/render.hpp"

namespace evigrid::output {

namespace {

constexpr int kLabelPx = 18;  // caption strip above the panels
constexpr std::uint8_t kBackground = 40;  // grey behind and between the panels

void draw_caption(cv::Mat& strip, int x0, const char* label) {
  cv::putText(strip, label, cv::Point(x0 + 4, kLabelPx - 5), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(255, 255, 255),
              1, cv::LINE_AA);
}

// Copies `src` into `dst` at column `x0` below the caption strip.
void place_panel(const cv::Mat& src, cv::Mat& dst, int x0) {
  src.copyTo(dst(cv::Rect(x0, kLabelPx, src.cols, src.rows)));
}

// Sets every pixel of an 8-bit 3-channel image (or view) to (b, g, r); cv::Mat::setTo allocates.
void fill_bgr(cv::Mat& m, std::uint8_t b, std::uint8_t g, std::uint8_t r) {
  for (int y = 0; y < m.rows; ++y) {
    std::uint8_t* p = m.ptr<std::uint8_t>(y);
    for (int x = 0; x < m.cols; ++x, p += 3) {
      p[0] = b;
      p[1] = g;
      p[2] = r;
    }
  }
}


}  // namespace

bool camera_panel_from_raw(const cv::Mat& raw, PixelFormat format, cv::Mat& dst) {
  const bool mono = format == PixelFormat::kMono8;
  const int min_factor = mono ? 1 : 2;
  if (raw.type() != CV_8UC1 || dst.cols <= 0 || dst.rows <= 0 || raw.cols < min_factor * dst.cols ||
      raw.rows < min_factor * dst.rows) {
    return false;
  }
  // Channel (0 B, 1 G, 2 R) of the sample at (row & 1, column & 1): all green for mono.
  std::array<int, 4> channel{1, 1, 1, 1};
  int r_row = 0, r_col = 0;
  if (bayer_red_site(format, r_row, r_col)) {
    channel[static_cast<std::size_t>(r_row * 2 + r_col)] = 2;
    channel[static_cast<std::size_t>((1 - r_row) * 2 + (1 - r_col))] = 0;
  }
  const auto bound = [](int i, int src, int n) {
    return static_cast<int>(static_cast<std::int64_t>(i) * src / n);
  };
  for (int y = 0; y < dst.rows; ++y) {
    std::uint8_t* out = dst.ptr<std::uint8_t>(y);
    const int y0 = bound(y, raw.rows, dst.rows), y1 = bound(y + 1, raw.rows, dst.rows);
    for (int x = 0; x < dst.cols; ++x) {
      const int x0 = bound(x, raw.cols, dst.cols), x1 = bound(x + 1, raw.cols, dst.cols);
      std::array<unsigned, 3> sum{0, 0, 0};
      std::array<unsigned, 3> count{0, 0, 0};
      for (int sy = y0; sy < y1; ++sy) {
        const std::uint8_t* in = raw.ptr<std::uint8_t>(sy);
        for (int sx = x0; sx < x1; ++sx) {
          const auto ch = static_cast<std::size_t>(channel[static_cast<std::size_t>((sy & 1) * 2 + (sx & 1))]);
          sum[ch] += in[sx];
          ++count[ch];
        }
      }
      if (mono) {
        const auto v = static_cast<std::uint8_t>((sum[1] + count[1] / 2) / count[1]);
        out[3 * x] = out[3 * x + 1] = out[3 * x + 2] = v;
      } else {
        for (std::size_t ch = 0; ch < 3; ++ch) out[3 * x + ch] = static_cast<std::uint8_t>((sum[ch] + count[ch] / 2) / count[ch]);
      }
    }
  }
  return true;
}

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

bool FrameImageSink::write_png(const std::string& file, const cv::Mat& image) {
  const std::size_t raw = image.total() * image.elemSize() + static_cast<std::size_t>(image.rows) + 4096;
  if (png_.capacity() < raw) png_.reserve(raw);  // an image's worst case: stored, not compressed
  if (!encode_png(image, 3, png_)) {  // flat colour images: level 3 is fast and small
    failures_.add(file + ": could not encode the PNG");
    return false;
  }
  errno = 0;
  std::FILE* f = std::fopen(file.c_str(), "wb");
  if (f == nullptr) {
    failures_.add(WriteFailures::message(file, errno));
    return false;
  }
  const bool wrote = std::fwrite(png_.data(), 1, png_.size(), f) == png_.size();
  int err = wrote ? 0 : errno;
  if (std::fclose(f) != 0 && err == 0) err = errno != 0 ? errno : EIO;
  if (!wrote || err != 0) {
    failures_.add(WriteFailures::message(file, err));
    std::remove(file.c_str());  // no truncated PNG left behind to be taken for an image
    return false;
  }
  return true;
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
  if (captions_.cols != total_w) {  // once per layout: cv::putText allocates on every call
    captions_.create(kLabelPx, total_w, CV_8UC3);
    fill_bgr(captions_, kBackground, kBackground, kBackground);
    int x = 0;
    if (config_.side_by_side) {
      draw_caption(captions_, x, "camera");
      x += camera_w;
    }
    for (const char* label : {"laser LG", "stereo SG", "fused FG"}) {
      draw_caption(captions_, x, label);
      x += grid_w;
    }
    draw_caption(captions_, x, "life-long (north up)");
  }
  captions_.copyTo(composite_(cv::Rect(0, 0, total_w, kLabelPx)));
  cv::Mat body = composite_(cv::Rect(0, kLabelPx, total_w, h));
  fill_bgr(body, kBackground, kBackground, kBackground);

  int x0 = 0;
  if (config_.side_by_side) {
    cv::Mat cam = composite_(cv::Rect(0, kLabelPx, camera_w, h));
    if (unit.has_stereo && unit.stereo != nullptr && !unit.stereo->left.empty()) {
      const cv::Mat& left = unit.stereo->left;
      if (!camera_panel_from_raw(left, unit.stereo->format, cam)) {
        if (unit.stereo->format == PixelFormat::kMono8) cv::cvtColor(left, camera_bgr_, cv::COLOR_GRAY2BGR);
        else cv::cvtColor(left, camera_bgr_, bayer_to_bgr_code(unit.stereo->format));
        cv::resize(camera_bgr_, cam, cam.size(), 0, 0, cv::INTER_LINEAR);  // allocates: images smaller than the panel only
      }
    } else {
      fill_bgr(cam, 0, 0, 0);
    }
    x0 = camera_w;
  }
  for (const EvidenceGrid* grid : {&unit.laser_grid, &unit.stereo_grid, &unit.fused_grid}) {
    render_local_grid(*grid, grid_);
    cv::resize(grid_, panel_, cv::Size(grid_w, h), 0, 0, cv::INTER_NEAREST);
    place_panel(panel_, composite_, x0);
    x0 += grid_w;
  }
  const GlobalMapParams& tiling = map_.map().params();
  const Pose2 here = trajectory_.back();
  const WorldWindow w = window_around(tiling, here.x_m, here.y_m, config_.window_half_extent_m);
  render_lifelong(map_.lifelong_layer(), map_.params().lifelong, w, window_);
  cv::resize(window_, window_panel_, cv::Size(h, h), 0, 0, cv::INTER_NEAREST);
  draw_trajectory(window_panel_, tiling, w, trajectory_, 2);
  place_panel(window_panel_, composite_, x0);

  char name[40];
  const int len = std::snprintf(name, sizeof name, "frame_%06llu.png", static_cast<unsigned long long>(unit.seq));
  frame_path_.resize(frame_dir_chars_);
  frame_path_.append(name, static_cast<std::size_t>(std::max(0, len)));
  if (write_png(frame_path_, composite_)) ++images_written_;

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
    ++video_frames_;
  }
}

void FrameImageSink::check_video() {
  // OpenCV's VideoWriter reports no failed write: the video is read back (demuxed, not decoded),
  // and a file with fewer frames than were written is an incomplete output.
  const std::string file = (out_dir_ / "drive.avi").string();
  std::uint64_t readable = 0;
  try {
    cv::VideoCapture back(file);
    while (back.isOpened() && readable < video_frames_ && back.grab()) ++readable;
  } catch (const cv::Exception&) {
    // counted as what was read before
  }
  if (readable < video_frames_) {
    failures_.add(file + ": incomplete: " + std::to_string(readable) + " of " + std::to_string(video_frames_) +
                  " frames readable (a write failed)");
  }
}

void FrameImageSink::on_finish() {
  if (video_.isOpened()) {
    video_.release();
    check_video();
  }
  const GlobalMap& map = map_.map();
  if (map.tile_count() == 0) return;
  if (const std::string why = raster_too_large(map, nullptr); !why.empty()) {
    // A sink does not throw; OUT/map/ refuses the same map with an error and exit status 1.
    spdlog::error("{} and {} not written: {}", (out_dir_ / "map_lifelong.png").string(),
                  (out_dir_ / "map_fused.png").string(), why);
    return;
  }
  const WorldWindow w = window_of_map(map);
  render_lifelong(map_.lifelong_layer(), map_.params().lifelong, w, final_);
  draw_trajectory(final_, map.params(), w, trajectory_, 1);
  write_png((out_dir_ / "map_lifelong.png").string(), final_);
  render_global_masses(map, MapLayer::kFused, w, final_);
  draw_trajectory(final_, map.params(), w, trajectory_, 1);
  write_png((out_dir_ / "map_fused.png").string(), final_);
}

}  // namespace evigrid::output
