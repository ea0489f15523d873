// PNG writer for the stereo debug images (see stereo_debug.hpp).
#include "tools/output/stereo_debug.hpp"

#include <cstdio>
#include <stdexcept>
#include <utility>

#include <opencv2/imgcodecs.hpp>
#include <spdlog/spdlog.h>

#include "pipeline/core_stages.hpp"

namespace evigrid::output {

int write_stereo_debug(const StereoDebugImages& images, const std::filesystem::path& dir, const std::string& stem) {
  std::filesystem::create_directories(dir);
  const std::pair<const char*, const cv::Mat*> parts[] = {
      {"left", &images.left},
      {"disparity", &images.disparity},
      {"ground", &images.ground},
      {"obstacles", &images.obstacles},
      {"v_disparity", &images.v_disparity},
      {"u_disparity", &images.u_disparity},
      {"figure", &images.figure},
  };
  int written = 0;
  for (const auto& [name, mat] : parts) {
    if (mat->empty()) continue;
    const std::filesystem::path file = dir / (stem + "_" + name + ".png");
    if (!cv::imwrite(file.string(), *mat)) throw std::runtime_error(file.string() + ": cannot write the PNG");
    ++written;
  }
  return written;
}

void StereoDebugSink::on_frame(const pipeline::FrameUnit& unit) {
  if (!unit.has_stereo) return;
  if (stereo_units_++ % static_cast<std::uint64_t>(every_n_) != 0) return;
  const StereoProcessor* processor = pipeline::CoreStereoStage::processor_of(unit.stereo_scratch.get());
  if (processor == nullptr) return;  // a skipped frame (no texture, bad size, ...): nothing to show
  char stem[32];
  std::snprintf(stem, sizeof(stem), "%06llu", static_cast<unsigned long long>(unit.seq));
  try {
    write_stereo_debug(processor->debug_images(), dir_, stem);
    ++frames_;
  } catch (const std::exception& e) {  // a sink must not throw: say it once, go on mapping
    if (frames_ >= 0) spdlog::error("--debug-stereo: {}; no more debug images", e.what());
    frames_ = -1;
    every_n_ = INT32_MAX;
  }
}

}  // namespace evigrid::output
