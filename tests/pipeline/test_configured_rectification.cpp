// The rectification the config asks for, as evigrid run and replay build it at start-up
// (tools/run/stereo_rectification.hpp): the RobotCar LUT files become the remap planes, a stereo
// calibration file the OpenCV maps and the rectified camera; nothing asked, nothing changed.
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "drivers/record/robotcar_writer.hpp"
#include "tests/support/temp_dir.hpp"
#include "tools/run/stereo_rectification.hpp"

namespace evigrid::cli {
namespace {

using ::testing::HasSubstr;

constexpr int kW = 64;
constexpr int kH = 32;

/// A LUT whose source column of pixel (r, c) is c + dx and source row r + dy, as the recorder writes one.
void write_lut(const std::filesystem::path& file, double dx, double dy) {
  std::vector<double> xs, ys;
  for (int r = 0; r < kH; ++r) {
    for (int c = 0; c < kW; ++c) {
      xs.push_back(c + dx);
      ys.push_back(r + dy);
    }
  }
  drivers::record::write_distortion_lut(file, xs, ys);
}

SensorSetup setup() {
  SensorSetup s;
  s.stereo.camera.width = kW;
  s.stereo.camera.height = kH;
  s.stereo.camera.f_px = 50.0;
  s.stereo.camera.baseline_m = 0.24;
  s.stereo.image.rectification = Rectification::kMaps;
  return s;
}

TEST(ConfiguredRectification, TheConfiguredLutsBecomeEachCamerasRemapPlanes) {
  const test::TempDir dir("evigrid_rectification_");
  write_lut(dir / "left.bin", 0.5, -0.25);
  write_lut(dir / "right.bin", -1.5, 2.0);
  SensorSetup s = setup();
  s.stereo.image.lut_left_path = (dir / "left.bin").string();
  s.stereo.image.lut_right_path = (dir / "right.bin").string();
  ASSERT_TRUE(apply_configured_rectification(s));
  ASSERT_FALSE(s.maps.empty());
  ASSERT_EQ(s.maps.left_x.size(), cv::Size(kW, kH));
  EXPECT_FLOAT_EQ(s.maps.left_x.at<float>(3, 10), 10.5F);
  EXPECT_FLOAT_EQ(s.maps.left_y.at<float>(3, 10), 2.75F);
  EXPECT_FLOAT_EQ(s.maps.right_x.at<float>(3, 10), 8.5F);
  EXPECT_FLOAT_EQ(s.maps.right_y.at<float>(3, 10), 5.0F);
  EXPECT_DOUBLE_EQ(s.stereo.camera.f_px, 50.0);  // LUTs leave the camera as configured

  // A LUT of another size than stereo.camera is refused naming the file; so is one camera's alone.
  SensorSetup wide = s;
  wide.stereo.camera.width = 2 * kW;
  try {
    apply_configured_rectification(wide);
    ADD_FAILURE() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr((dir / "left.bin").string() + ": size"));
  }
  SensorSetup one = setup();
  one.stereo.image.lut_left_path = (dir / "left.bin").string();
  EXPECT_THROW(apply_configured_rectification(one), std::runtime_error);
}

TEST(ConfiguredRectification, ACalibrationFileGivesTheMapsAndTheRectifiedCamera) {
  const test::TempDir dir("evigrid_rectification_");
  const std::string file = (dir / "calib.yaml").string();
  {
    cv::FileStorage fs(file, cv::FileStorage::WRITE);
    const cv::Mat k = (cv::Mat_<double>(3, 3) << 60, 0, 32, 0, 60, 16, 0, 0, 1);
    const cv::Mat d = (cv::Mat_<double>(1, 5) << -0.05, 0, 0, 0, 0);
    fs << "image_width" << kW << "image_height" << kH << "K1" << k << "D1" << d << "K2" << k << "D2" << d << "R"
       << cv::Mat::eye(3, 3, CV_64F) << "T" << (cv::Mat_<double>(3, 1) << -0.3, 0, 0);
  }
  SensorSetup s = setup();
  s.stereo.image.calibration_path = file;
  ASSERT_TRUE(apply_configured_rectification(s));
  ASSERT_FALSE(s.maps.empty());
  EXPECT_EQ(s.maps.right_x.size(), cv::Size(kW, kH));
  EXPECT_NEAR(s.stereo.camera.baseline_m, 0.3, 1e-9);  // |T|, not the configured 0.24
  EXPECT_NE(s.stereo.camera.f_px, 50.0);
  EXPECT_NEAR(s.stereo.camera.f_px, 60.0, 10.0);
}

TEST(ConfiguredRectification, NothingAskedChangesNothing) {
  SensorSetup none = setup();
  none.stereo.image.rectification = Rectification::kNone;
  none.stereo.image.lut_left_path = "/nonexistent/left.bin";  // not read: rectification is none
  none.stereo.image.lut_right_path = "/nonexistent/right.bin";
  EXPECT_FALSE(apply_configured_rectification(none));
  EXPECT_TRUE(none.maps.empty());
  SensorSetup neither = setup();  // maps, but no file named: the log's own LUTs stay
  neither.maps.left_x = cv::Mat(kH, kW, CV_32FC1, cv::Scalar(7.0F));
  EXPECT_FALSE(apply_configured_rectification(neither));
  EXPECT_FLOAT_EQ(neither.maps.left_x.at<float>(0, 0), 7.0F);
}

}  // namespace
}  // namespace evigrid::cli
