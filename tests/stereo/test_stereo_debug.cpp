// The stereo debug writer: every Fig. 3 part lands as a PNG that decodes to what was rendered.
#include <filesystem>
#include <string>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "tests/stereo/stereo_test_scene.hpp"
#include "tools/output/stereo_debug.hpp"

namespace evigrid {
namespace {

TEST(StereoDebugWriter, WritesEveryPartAsADecodablePng) {
  test::TestScene sc;
  sc.camera = test::test_camera(640, 1.8, 0.0);
  sc.boxes.push_back(test::TestBox{10.0, 11.0, -1.0, 1.0, 0.0, 1.5});
  StereoParams p;
  p.camera = sc.camera;
  StereoProcessor proc(p);
  GridGeometry g;
  g.width = 150;
  g.height = 125;
  g.origin_x_m = -10;
  g.origin_y_m = -25;
  EvidenceGrid sg(g);
  ASSERT_EQ(proc.process(test::render_test_pair(sc, true), sg).status, StereoStatus::kOk);
  const StereoDebugImages im = proc.debug_images();
  const std::filesystem::path dir = std::filesystem::path(testing::TempDir()) / "stereo_debug_test";
  std::filesystem::remove_all(dir);
  EXPECT_EQ(output::write_stereo_debug(im, dir, "000042"), 7);
  const cv::Mat fig = cv::imread((dir / "000042_figure.png").string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(fig.empty());
  EXPECT_EQ(fig.size(), im.figure.size());
  EXPECT_EQ(cv::norm(fig, im.figure, cv::NORM_INF), 0.0);
  for (const char* part : {"left", "disparity", "ground", "obstacles", "v_disparity", "u_disparity"}) {
    EXPECT_TRUE(std::filesystem::exists(dir / (std::string("000042_") + part + ".png"))) << part;
  }
  EXPECT_THROW(output::write_stereo_debug(im, "/proc/no_such_dir", "x"), std::exception);
}

}  // namespace
}  // namespace evigrid
