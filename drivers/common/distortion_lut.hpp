// A RobotCar distortion LUT (`models/<camera>_distortion_lut.bin`, robotcar-format.md): for every
// pixel of the undistorted image, row-major, first the W·H source columns, then the W·H source
// rows, as little-endian float64. Read once at start-up into the two remap planes cv::remap takes;
// the one reader of the format (the replay's models/ LUTs and the config's stereo.image.lut_left /
// lut_right both come here).
#pragma once

#include <cstdint>
#include <filesystem>

#include <opencv2/core.hpp>

namespace evigrid::drivers {

/// Bytes of a LUT for an image of `size`: 2·W·H·8.
[[nodiscard]] inline std::uintmax_t distortion_lut_bytes(cv::Size size) {
  return 16U * static_cast<std::uintmax_t>(size.width) * static_cast<std::uintmax_t>(size.height);
}

/// Reads `file` into `map_x`, `map_y` (CV_32FC1, `size`). Throws std::runtime_error naming the file
/// when it cannot be read or its size is not distortion_lut_bytes(size).
void read_distortion_lut(const std::filesystem::path& file, cv::Size size, cv::Mat& map_x, cv::Mat& map_y);

}  // namespace evigrid::drivers
