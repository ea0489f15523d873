// RobotCar distortion LUTs (see distortion_lut.hpp).
#include "drivers/common/distortion_lut.hpp"

#include <cstddef>
#include <fstream>
#include <stdexcept>
#include <string>
#include <system_error>
#include <vector>

#include "drivers/common/robotcar_format.hpp"

namespace evigrid::drivers {

void read_distortion_lut(const std::filesystem::path& file, cv::Size size, cv::Mat& map_x, cv::Mat& map_y) {
  std::error_code ec;
  const std::uintmax_t bytes = std::filesystem::file_size(file, ec);
  if (ec) throw std::runtime_error(file.string() + ": cannot read the distortion LUT: " + ec.message());
  const std::uintmax_t expected = distortion_lut_bytes(size);
  if (size.width <= 0 || size.height <= 0 || bytes != expected) {
    throw std::runtime_error(file.string() + ": size " + std::to_string(bytes) + " bytes, expected 2*" +
                             std::to_string(size.width) + "*" + std::to_string(size.height) +
                             " float64 = " + std::to_string(expected));
  }
  std::ifstream in(file, std::ios::binary);
  std::vector<unsigned char> raw(static_cast<std::size_t>(bytes));
  if (!in || !in.read(reinterpret_cast<char*>(raw.data()), static_cast<std::streamsize>(raw.size()))) {
    throw std::runtime_error(file.string() + ": cannot read the distortion LUT");
  }
  const auto n = static_cast<std::size_t>(size.area());
  map_x.create(size, CV_32FC1);
  map_y.create(size, CV_32FC1);
  auto* px = map_x.ptr<float>();
  auto* py = map_y.ptr<float>();
  for (std::size_t i = 0; i < n; ++i) {
    px[i] = static_cast<float>(robotcar::f64_le(raw.data() + 8 * i));
    py[i] = static_cast<float>(robotcar::f64_le(raw.data() + 8 * (n + i)));
  }
}

}  // namespace evigrid::drivers
