// Rendering: colours and orientation of local grids and of the life-long map.
#include <gtest/gtest.h>

#include "tools/output/render.hpp"

namespace evigrid::output {
namespace {

TEST(Render, MassColoursFollowTheLegend) {
  EXPECT_EQ(mass_colour(kVacuous), cv::Vec3b(128, 128, 128));
  EXPECT_EQ(mass_colour(Bba{0, 1, 0, 0}), cv::Vec3b(0, 255, 0));
  EXPECT_EQ(mass_colour(Bba{0, 0, 1, 0}), cv::Vec3b(0, 0, 255));
  EXPECT_EQ(mass_colour(Bba{1, 0, 0, 0}), cv::Vec3b(0, 0, 0));
}

TEST(Render, LocalGridHasForwardUpAndRightToTheRight) {
  EvidenceGrid g(GridGeometry{0.5, 0.0, -1.0, 3, 2, Frame::kVehicle});  // x 0..1.5 fwd, y -1..0
  g.set(CellIndex{2, 0}, Bba{0, 0, 1, 0});  // far ahead, on the left (y < 0)
  g.set(CellIndex{0, 1}, Bba{0, 1, 0, 0});  // close, on the right
  cv::Mat img;
  render_local_grid(g, img);
  ASSERT_EQ(img.rows, 3);
  ASSERT_EQ(img.cols, 2);
  EXPECT_EQ(img.at<cv::Vec3b>(0, 0), cv::Vec3b(0, 0, 255));  // top-left: red
  EXPECT_EQ(img.at<cv::Vec3b>(2, 1), cv::Vec3b(0, 255, 0));  // bottom-right: green
  EXPECT_EQ(img.at<cv::Vec3b>(1, 0), cv::Vec3b(128, 128, 128));
}

TEST(Render, LifelongMapIsNorthUpInThePapersColours) {
  const GlobalMapParams tiling{1.0, 4};
  LifelongLayer layer(tiling);
  LifelongTile& t = layer.insert_tile(TileCoord{0, 0});
  // Cell (gx 3, gy 0): north-most row, west-most column. Cell (gx 0, gy 3): south-east.
  t.state[index_in_tile(WorldCell{3, 0}, tiling)] = static_cast<std::uint8_t>(LifelongState::kFO);
  t.state[index_in_tile(WorldCell{0, 3}, tiling)] = static_cast<std::uint8_t>(LifelongState::kCO);
  LifelongParams params;
  params.timeout_s = 1e9;
  cv::Mat img;
  const WorldWindow w{WorldCell{0, 0}, 4, 5};  // one column beyond the tile: U
  render_lifelong(layer, params, w, img);
  ASSERT_EQ(img.rows, 4);
  ASSERT_EQ(img.cols, 5);
  EXPECT_EQ(img.at<cv::Vec3b>(0, 0), kStateColours[4]);  // blue, top-left
  EXPECT_EQ(img.at<cv::Vec3b>(3, 3), kStateColours[3]);  // red, bottom
  EXPECT_EQ(img.at<cv::Vec3b>(0, 4), kStateColours[0]);  // outside every tile: black
}

TEST(Render, TrajectoryIsYellowWhereTheVehicleWent) {
  const GlobalMapParams tiling{1.0, 8};
  cv::Mat img(8, 8, CV_8UC3, cv::Scalar(0, 0, 0));
  const WorldWindow w{WorldCell{0, 0}, 8, 8};
  const std::vector<Pose2> path{{0.5, 0.5, 0.0}, {6.5, 0.5, 0.0}};  // northward along the west edge
  draw_trajectory(img, tiling, w, path);
  EXPECT_EQ(img.at<cv::Vec3b>(7, 0), kTrajectoryColour);
  EXPECT_EQ(img.at<cv::Vec3b>(2, 0), kTrajectoryColour);
  EXPECT_EQ(img.at<cv::Vec3b>(4, 5), cv::Vec3b(0, 0, 0));
}

TEST(Render, WindowOfMapCoversEveryTile) {
  GlobalMap map(GlobalMapParams{0.5, 16});
  map.insert_tile(TileCoord{-1, 2});
  map.insert_tile(TileCoord{1, 3});
  const WorldWindow w = window_of_map(map);
  EXPECT_EQ(w.min_cell.gx, -16);
  EXPECT_EQ(w.min_cell.gy, 32);
  EXPECT_EQ(w.cells_x, 48);
  EXPECT_EQ(w.cells_y, 32);
}

}  // namespace
}  // namespace evigrid::output
