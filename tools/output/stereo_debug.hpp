// Writes the stereo model's intermediate images (the seed's Fig. 3) as PNGs, for
// `evigrid replay --debug-stereo` and the README. The core renders them (StereoProcessor::
// debug_images(), no file access); this is the file side.
#pragma once

#include <filesystem>
#include <string>

#include "evigrid/stereo_processor.hpp"
#include "pipeline/sink.hpp"

namespace evigrid::output {

/// Writes DIR/<stem>_{left,disparity,ground,obstacles,v_disparity,u_disparity,figure}.png
/// (DIR is created). Returns the number of files written; throws std::runtime_error naming the
/// file that could not be written.
int write_stereo_debug(const StereoDebugImages& images, const std::filesystem::path& dir, const std::string& stem);

/// `evigrid replay --debug-stereo`: at the serial end, for every `every_n`-th frame unit that holds
/// a stereo pair the model used, writes its intermediate images as OUT/debug_stereo/<seq>_*.png.
/// (A debugging aid: it writes files on the serial end and so slows the run down.)
class StereoDebugSink final : public pipeline::FrameSink {
 public:
  StereoDebugSink(std::filesystem::path dir, int every_n) : dir_(std::move(dir)), every_n_(every_n < 1 ? 1 : every_n) {}
  void on_frame(const pipeline::FrameUnit& unit) override;
  [[nodiscard]] int frames_written() const { return frames_; }

 private:
  std::filesystem::path dir_;
  int every_n_;
  std::uint64_t stereo_units_ = 0;
  int frames_ = 0;
};

}  // namespace evigrid::output
