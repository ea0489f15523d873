// PNG writer for the stereo debug images (see stereo_debug.hpp).
#include "tools/output/stereo_debug.hpp"

#include <stdexcept>
#include <utility>

#include <opencv2/imgcodecs.hpp>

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

}  // namespace evigrid::output
