// The RobotCar distortion LUT reader: the two remap planes from little-endian float64, and a file
// of the wrong size or none at all refused naming it.
#include <bit>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "drivers/common/distortion_lut.hpp"
#include "tests/support/temp_dir.hpp"

namespace evigrid::drivers {
namespace {

using ::testing::HasSubstr;

/// `values` as little-endian float64, whatever the host's order: encoded here, not by the
/// recorder's writer, so that the reader is checked against the format, and any value count.
void write_lut(const std::filesystem::path& file, const std::vector<double>& values) {
  std::string bytes;
  for (const double v : values) {
    const auto bits = std::bit_cast<std::uint64_t>(v);
    for (int i = 0; i < 8; ++i) bytes.push_back(static_cast<char>((bits >> (8U * static_cast<unsigned>(i))) & 0xFFU));
  }
  std::ofstream(file, std::ios::binary) << bytes;
}

std::string error_of(const std::filesystem::path& file, cv::Size size) {
  cv::Mat x, y;
  try {
    read_distortion_lut(file, size, x, y);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(DistortionLut, SourceColumnsThenRowsBecomeTheTwoRemapPlanesRowMajor) {
  const test::TempDir dir("evigrid_lut_");
  // 3 x 2 image: columns 0.5 … 5.5, then rows 10 … 15.
  write_lut(dir.path / "lut.bin", {0.5, 1.5, 2.5, 3.5, 4.5, 5.5, 10, 11, 12, 13, 14, 15});
  cv::Mat x, y;
  read_distortion_lut(dir.path / "lut.bin", cv::Size(3, 2), x, y);
  ASSERT_EQ(x.size(), cv::Size(3, 2));
  ASSERT_EQ(x.type(), CV_32FC1);
  ASSERT_EQ(y.type(), CV_32FC1);
  EXPECT_FLOAT_EQ(x.at<float>(0, 0), 0.5F);
  EXPECT_FLOAT_EQ(x.at<float>(1, 0), 3.5F);  // row 1, column 0: value 3
  EXPECT_FLOAT_EQ(x.at<float>(1, 2), 5.5F);
  EXPECT_FLOAT_EQ(y.at<float>(0, 1), 11.0F);
  EXPECT_FLOAT_EQ(y.at<float>(1, 2), 15.0F);
  EXPECT_EQ(distortion_lut_bytes(cv::Size(3, 2)), 96U);
  EXPECT_EQ(distortion_lut_bytes(cv::Size(1280, 960)), 19'660'800U);
}

TEST(DistortionLut, AFileOfAnotherSizeOrNoneIsRefusedNamingIt) {
  const test::TempDir dir("evigrid_lut_");
  write_lut(dir.path / "short.bin", std::vector<double>(11, 1.0));
  EXPECT_THAT(error_of(dir.path / "short.bin", cv::Size(3, 2)),
              HasSubstr((dir.path / "short.bin").string() + ": size 88 bytes, expected 2*3*2 float64 = 96"));
  // The right bytes for another image size are refused too.
  write_lut(dir.path / "other.bin", std::vector<double>(12, 1.0));
  EXPECT_THAT(error_of(dir.path / "other.bin", cv::Size(2, 3)), ::testing::IsEmpty());  // same count: accepted
  EXPECT_THAT(error_of(dir.path / "other.bin", cv::Size(4, 2)), HasSubstr("expected 2*4*2 float64 = 128"));
  EXPECT_THAT(error_of(dir.path / "absent.bin", cv::Size(3, 2)),
              HasSubstr((dir.path / "absent.bin").string() + ": cannot read the distortion LUT"));
}

}  // namespace
}  // namespace evigrid::drivers
