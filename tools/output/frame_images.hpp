// Pictures of a run for people (README "Outputs"), a per-frame sink at the serial end:
//   OUT/frames/frame_NNNNNN.png   every output.every_n_frames-th frame unit (NNNNNN = unit seq),
//                                 panels left to right: [left camera] | LG | SG | FG | life-long
//                                 map around the vehicle. LG/SG/FG forward up (vehicle frame), the
//                                 life-long window north up with the trajectory so far in yellow.
//   OUT/drive.avi                 the same images as an MJPG video (output.video)
//   OUT/map_lifelong.png          at the end: the life-long states of the whole map, north up,
//                                 one pixel per global cell, the whole trajectory in yellow
//   OUT/map_fused.png             at the end: the fused global masses (mass colours), trajectory too
// The final images cover window_of_map(): every tile of the map; pixel (row r, column c) is world
// cell (gx0 + H − 1 − r, gy0 + c), gx0/gy0 those of OUT/map/geometry.json's origin.
// Cheap at the serial end: only every Nth unit is drawn, into cv::Mat buffers reused across frames;
// after the first image nothing is allocated per image (`evigrid bench` counts it; captions drawn
// once per layout, the camera panel made from the raw image by block means, PNGs encoded with
// libpng into a reused buffer).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>
#include <opencv2/videoio.hpp>

#include "evigrid/geometry.hpp"
#include "evigrid/messages.hpp"
#include "pipeline/core_stages.hpp"
#include "pipeline/sink.hpp"
#include "tools/output/output_config.hpp"
#include "tools/output/write_failures.hpp"

namespace evigrid::output {

/// The camera panel straight from the raw image, into `dst` (CV_8UC3, its size the panel's): panel
/// pixel (x, y) is the mean of each colour's samples in its source block, columns
/// [x·W/w, (x+1)·W/w) and rows [y·H/h, (y+1)·H/h) (integer bounds; exactly k×k blocks when the
/// image is k times the panel, as RobotCar's 1280×960 is). Any image at least the panel's size
/// (twice it for Bayer, so that every block holds all three colours) takes it: 1280×960, 640×480,
/// 1920×1200, the fake camera's 512×512. False for smaller images; the sink then demosaics and
/// enlarges with OpenCV (which allocates). Allocation-free, and cheaper than a full-resolution
/// cv::cvtColor, which also takes OpenCV thread-local memory the first time each worker runs it.
bool camera_panel_from_raw(const cv::Mat& raw, PixelFormat format, cv::Mat& dst);

class FrameImageSink final : public pipeline::FrameSink {
 public:
  FrameImageSink(const pipeline::CoreMapStage& map, const OutputConfig& config, const std::filesystem::path& out_dir);
  void on_frame(const pipeline::FrameUnit& unit) override;
  void on_finish() override;

  [[nodiscard]] std::uint64_t images_written() const { return images_written_; }
  /// Frame and final map images that could not be written (counted, the first few logged).
  [[nodiscard]] const WriteFailures& failures() const { return failures_; }

 private:
  void render(const pipeline::FrameUnit& unit);
  bool write_png(const std::string& file, const cv::Mat& image);  // false: counted in failures_
  void check_video();  // after release: every frame written is in the file, or a failure

  const pipeline::CoreMapStage& map_;
  OutputConfig config_;
  std::filesystem::path out_dir_;
  std::string frame_path_;          // OUT/frames/ + the current image's name (reserved once)
  std::size_t frame_dir_chars_ = 0;
  // The poses drawn as the trajectory: a new point once the vehicle moved kTrajectoryStepM from the
  // previous one (the last point always follows the vehicle), so standing still or looping over
  // the same drive adds nothing per frame; memory grows with the distance driven only.
  static constexpr double kTrajectoryStepM = 0.25;
  std::vector<Pose2> trajectory_;
  std::uint64_t units_ = 0;
  std::uint64_t images_written_ = 0;
  bool video_failed_ = false;
  std::uint64_t video_frames_ = 0;
  WriteFailures failures_;
  cv::VideoWriter video_;
  // Reused buffers (each keeps one size over the run, so none is reallocated after the first image).
  cv::Mat grid_, panel_, camera_bgr_, composite_, window_, window_panel_, final_;
  cv::Mat captions_;                 // the caption strip of the current layout, drawn once
  std::vector<unsigned char> png_;   // the encoded PNG, reused
};

}  // namespace evigrid::output
