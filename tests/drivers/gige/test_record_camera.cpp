// `evigrid record --camera 127.0.0.1,127.0.0.2 --duration 3 --out DIR` against two
// arv-fake-gv-camera-0.8 processes (in a private network namespace): a RobotCar-format stereo log
// with paired left/right PNGs named by the timestamps listed in stereo.timestamps.
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "tests/drivers/gige/gige_test_support.hpp"

namespace evigrid::testing {
namespace {

namespace fs = std::filesystem;

TEST(RecordCamera, TwoFakeCamerasGivePairedRobotcarStereoLog) {
  EVIGRID_RUN_IN_NETNS();
  auto left = start_fake_camera_process("127.0.0.1");
  auto right = start_fake_camera_process("127.0.0.2");
  ASSERT_TRUE(left && right) << "arv-fake-gv-camera-0.8 did not start";
  const fs::path dir = fs::temp_directory_path() / ("evigrid-record-camera-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  std::string out;
  const int rc = run_command(std::string(EVIGRID_CLI) + " record --camera 127.0.0.1,127.0.0.2 --duration 3 --out " +
                         dir.string(),
                     &out);
  ASSERT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("stereo pairs"), std::string::npos) << out;

  std::ifstream ts(dir / "stereo.timestamps");
  ASSERT_TRUE(ts.good()) << "no stereo.timestamps in " << dir;
  std::vector<std::int64_t> stamps;
  std::string line;
  while (std::getline(ts, line)) {
    std::istringstream ls(line);
    std::int64_t t = 0;
    int chunk = 0;
    ASSERT_TRUE(ls >> t >> chunk) << "bad line '" << line << "'";
    EXPECT_EQ(chunk, 1);
    stamps.push_back(t);
  }
  // 3 s at the default 16 Hz is 48 pairs; allow for a loaded machine.
  EXPECT_GE(stamps.size(), 15U);
  for (std::size_t i = 0; i < stamps.size(); ++i) {
    if (i > 0) {
      EXPECT_GT(stamps[i], stamps[i - 1]);
    }
    for (const char* side : {"left", "right"}) {
      const fs::path png = dir / "stereo" / side / (std::to_string(stamps[i]) + ".png");
      const cv::Mat img = cv::imread(png.string(), cv::IMREAD_UNCHANGED);
      ASSERT_FALSE(img.empty()) << png;
      EXPECT_EQ(img.type(), CV_8UC1) << png;
      EXPECT_EQ(img.cols, 512);
      EXPECT_EQ(img.rows, 512);
      // The fake camera serves a diagonal ramp: neighbours along a row differ.
      EXPECT_NE(img.at<std::uint8_t>(10, 10), img.at<std::uint8_t>(10, 11)) << png;
    }
  }
  // Nothing but listed pairs: as many PNGs on each side as timestamps.
  for (const char* side : {"left", "right"}) {
    std::size_t n = 0;
    for (const auto& e : fs::directory_iterator(dir / "stereo" / side)) n += e.path().extension() == ".png";
    EXPECT_EQ(n, stamps.size()) << side;
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace evigrid::testing
