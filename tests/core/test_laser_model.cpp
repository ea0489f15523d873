// The evidential laser model: literal expected grids for the rules in laser_model.hpp.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "evigrid/laser_model.hpp"
#include "evigrid/ldmrs_geometry.hpp"
#include "evigrid/local_grid.hpp"
#include "tests/core/grid_literal.hpp"

namespace evigrid {
namespace {

using Rows = std::vector<std::string>;
using testing::render;

// 1 m cells, x ∈ [−1, 12), y ∈ [−1, 2): 13 × 3 cells. The sensor sits at (0.5, 0.5), the centre
// of cell (1, 1), at the height of the vehicle origin, axes aligned with the vehicle's.
GridGeometry small_geometry() { return GridGeometry{1.0, -1.0, -1.0, 13, 3, Frame::kVehicle}; }
Pose3 sensor_pose() { return pose_from_xyzrpy(0.5, 0.5, 0.0, 0.0, 0.0, 0.0); }

LaserPoint point(double x, double y, int layer, std::uint8_t flags = 0, double z = 0.0) {
  LaserPoint p;
  p.x_m = static_cast<float>(x);
  p.y_m = static_cast<float>(y);
  p.z_m = static_cast<float>(z);
  p.layer = static_cast<std::int8_t>(layer);
  p.flags = flags;
  return p;
}

// Three echoes of a wall 10 m ahead of the sensor, in the scanner frame.
LaserScan wall_scan(int layer = 1, std::uint8_t flags = 0) {
  LaserScan s;
  for (double y : {-1.0, 0.0, 1.0}) s.points.push_back(point(10.0, y, layer, flags));
  return s;
}

Rows build(const LaserScan& scan, const LaserModelParams& p, const Pose3& pose = sensor_pose()) {
  EvidenceGrid g(small_geometry());
  LaserGridScratch scratch;
  build_laser_grid(scan, pose, p, g, scratch);
  return render(g);
}

const Rows kWall = {
    "......FFFFFO.",
    ".FFFFFFFFFFO.",
    "......FFFFFO.",
};
const Rows kEmpty = {
    ".............",
    ".............",
    ".............",
};

TEST(LaserModel, WallTenMetresAheadIsOccupiedWithFreeSpaceBeforeIt) {
  EXPECT_EQ(build(wall_scan(), LaserModelParams{}), kWall);
}

TEST(LaserModel, MassesAreLambdaOnTouchedCellsAndVacuousElsewhere) {
  LaserModelParams p;
  p.lambda = 0.6F;
  EvidenceGrid g(small_geometry());
  LaserGridScratch scratch;
  build_laser_grid(wall_scan(), sensor_pose(), p, g, scratch);
  EXPECT_EQ(g.at(CellIndex{11, 1}), (Bba{0.0F, 0.0F, 0.6F, 1.0F - 0.6F}));
  EXPECT_EQ(g.at(CellIndex{5, 1}), (Bba{0.0F, 0.6F, 0.0F, 1.0F - 0.6F}));
  EXPECT_EQ(g.at(CellIndex{12, 1}), kVacuous);
  EXPECT_EQ(g.at(CellIndex{2, 0}), kVacuous);
  EXPECT_EQ(scratch.stats.occupied_cells, 3U);
  EXPECT_EQ(scratch.stats.used, 3U);
}

TEST(LaserModel, FreeRayStopsAtACellOccupiedInThisScan) {
  // A low obstacle at 5 m on layer 0 and the wall at 10 m on layer 2, both straight ahead: the
  // cell crossed by the wall's ray and hit by the obstacle's stays occupied, nothing beyond the
  // obstacle is cleared by that ray.
  LaserScan s;
  s.points.push_back(point(10.0, 0.0, 2));
  s.points.push_back(point(5.0, 0.0, 0));
  EXPECT_EQ(build(s, LaserModelParams{}), (Rows{
                                               ".............",
                                               ".FFFFFO....O.",
                                               ".............",
                                           }));
  // The order of the points does not matter.
  std::swap(s.points[0], s.points[1]);
  EXPECT_EQ(build(s, LaserModelParams{}), (Rows{
                                               ".............",
                                               ".FFFFFO....O.",
                                               ".............",
                                           }));
}

TEST(LaserModel, LayerSelectionChangesTheGrid) {
  LaserScan s;
  s.points.push_back(point(10.0, 0.0, 2));
  s.points.push_back(point(5.0, 0.0, 0));
  LaserModelParams only_low;
  only_low.layer_mask = 0x01;
  EXPECT_EQ(build(s, only_low), (Rows{
                                    ".............",
                                    ".FFFFFO......",
                                    ".............",
                                }));
  LaserModelParams only_high;
  only_high.layer_mask = 0x04;
  EXPECT_EQ(build(s, only_high), (Rows{
                                     ".............",
                                     ".FFFFFFFFFFO.",
                                     ".............",
                                 }));
  LaserModelParams none;
  none.layer_mask = 0x02;
  EXPECT_EQ(build(s, none), kEmpty);
}

TEST(LaserModel, UnknownLayerComesFromTheElevation) {
  // Layer −1 at the elevation of layer 0 (−1.2°, pointing down: z down is positive) and of layer 3.
  const double r = 10.0;
  LaserScan s;
  s.points.push_back(point(r, 0.0, -1, 0, r * std::tan(1.2 * kDegToRad)));
  LaserModelParams layer0;
  layer0.layer_mask = 0x01;
  EXPECT_EQ(build(s, layer0)[1], ".FFFFFFFFFFO.");
  LaserModelParams layer3;
  layer3.layer_mask = 0x08;
  EXPECT_EQ(build(s, layer3)[1], ".............");
  // Outside every layer's band (5° up): rejected whatever the mask.
  LaserScan off;
  off.points.push_back(point(r, 0.0, -1, 0, -r * std::tan(5.0 * kDegToRad)));
  EXPECT_EQ(build(off, LaserModelParams{}), kEmpty);
}

TEST(LaserModel, ReturnBeyondMaxRangeLeavesNoOccupiedCell) {
  LaserModelParams p;
  p.max_range_m = 8.0;
  p.clear_to_max_range = true;
  // The rays clear up to 8 m from the sensor (x = 8.5 → cell 9); the outer rays reach row 0/2 at
  // x = 5.5 as before and end at x ≈ 8.46.
  EXPECT_EQ(build(wall_scan(), p), (Rows{
                                       "......FFFF...",
                                       ".FFFFFFFFF...",
                                       "......FFFF...",
                                   }));
  p.clear_to_max_range = false;
  EXPECT_EQ(build(wall_scan(), p), kEmpty);
  p.max_range_m = 10.5;
  EXPECT_EQ(build(wall_scan(), p)[1], ".FFFFFFFFFFO.");
}

TEST(LaserModel, MinRangeDropsCloseEchoes) {
  LaserScan s;
  s.points.push_back(point(1.0, 0.0, 1));
  LaserModelParams p;
  p.min_range_m = 0.5;
  EXPECT_EQ(build(s, p)[1], ".FO..........");
  p.min_range_m = 1.5;
  EXPECT_EQ(build(s, p), kEmpty);
}

TEST(LaserModel, FlaggedEchoesAreRejectedByOption) {
  struct Case {
    std::uint8_t flag;
    bool LaserModelParams::*option;
  };
  for (const Case c : {Case{kPointGround, &LaserModelParams::reject_ground},
                       Case{kPointClutter, &LaserModelParams::reject_clutter},
                       Case{kPointDirt, &LaserModelParams::reject_dirt},
                       Case{kPointTransparent, &LaserModelParams::reject_transparent}}) {
    LaserModelParams p;
    p.ground_echoes_clear = false;
    p.*(c.option) = true;
    EXPECT_EQ(build(wall_scan(1, c.flag), p), kEmpty) << int(c.flag);
    p.*(c.option) = false;
    EXPECT_EQ(build(wall_scan(1, c.flag), p), kWall) << int(c.flag);
  }
  // Defaults: ground, clutter and dirt rejected, transparent kept.
  const LaserModelParams d;
  EXPECT_TRUE(d.reject_ground && d.reject_clutter && d.reject_dirt && !d.reject_transparent);
}

TEST(LaserModel, HeightFilterDropsEchoesNearTheGround) {
  // Scanner 1.0 m above the ground (vehicle z down: ground at z = 1.6, scanner at z = 0.6).
  const Pose3 pose = pose_from_xyzrpy(0.5, 0.5, 0.6, 0.0, 0.0, 0.0);
  LaserScan s;
  s.points.push_back(point(10.0, 0.0, 1, 0, 0.9));  // 0.1 m above the ground
  LaserModelParams p;
  p.ground_z_m = 1.6;
  p.reject_below_height_m = 0.0;  // off
  EXPECT_EQ(build(s, p, pose)[1], ".FFFFFFFFFFO.");
  p.reject_below_height_m = 0.3;
  p.ground_echoes_clear = false;
  EXPECT_EQ(build(s, p, pose), kEmpty);
  p.ground_z_m = 1.0;  // ground assumed higher up: the echo lies 0.5 m below it, rejected
  EXPECT_EQ(build(s, p, pose), kEmpty);
  p.ground_z_m = 1.6;
  p.ground_z_m = 2.0;  // the echo is 0.5 m above this ground: kept
  EXPECT_EQ(build(s, p, pose)[1], ".FFFFFFFFFFO.");
}

TEST(LaserModel, GroundEchoesClearTheCellsBeforeThemByOption) {
  // A ground-flagged echo and an echo below the height limit: no obstacle, but with
  // ground_echoes_clear the beam proves the cells up to the echo (its own cell included) free.
  LaserModelParams p;
  p.reject_ground = true;
  p.ground_echoes_clear = true;
  LaserScan flagged;
  flagged.points.push_back(point(10.0, 0.0, 0, kPointGround));
  EXPECT_EQ(build(flagged, p), (Rows{
                                   ".............",
                                   ".FFFFFFFFFFF.",
                                   ".............",
                               }));
  const Pose3 pose = pose_from_xyzrpy(0.5, 0.5, 0.6, 0.0, 0.0, 0.0);
  LaserScan low;
  low.points.push_back(point(6.0, 0.0, 0, 0, 0.95));  // 0.05 m above the ground at z = 1.6
  p.ground_z_m = 1.6;
  p.reject_below_height_m = 0.3;
  EXPECT_EQ(build(low, p, pose)[1], ".FFFFFFF.....");
  p.ground_echoes_clear = false;
  EXPECT_EQ(build(low, p, pose), kEmpty);
  // A ground echo never clears through an obstacle hit in the same scan.
  p.ground_echoes_clear = true;
  flagged.points.push_back(point(4.0, 0.0, 2));
  EXPECT_EQ(build(flagged, p)[1], ".FFFFO.......");
}

TEST(LaserModel, SensorPoseMovesAndTurnsTheRays) {
  // The scanner turned by 180° about z, 11 m ahead at (11.5, 0.5): its echo 10 m "ahead" lies at
  // x = 1.5 in the vehicle frame, and the free cells run from x = 11.5 back to it.
  const Pose3 pose = pose_from_xyzrpy(11.5, 0.5, 0.0, 0.0, 0.0, std::numbers::pi);
  LaserScan s;
  s.points.push_back(point(10.0, 0.0, 1));
  EXPECT_EQ(build(s, LaserModelParams{}, pose), (Rows{
                                                    ".............",
                                                    "..OFFFFFFFFFF",
                                                    ".............",
                                                }));
}

TEST(LaserModel, ImpactOutsideTheGridStillClearsInside) {
  LaserScan s;
  s.points.push_back(point(20.0, 0.0, 1));
  LaserGridScratch scratch;
  EvidenceGrid g(small_geometry());
  build_laser_grid(s, sensor_pose(), LaserModelParams{}, g, scratch);
  EXPECT_EQ(render(g)[1], ".FFFFFFFFFFFF");
  EXPECT_EQ(scratch.stats.outside_grid, 1U);
  EXPECT_EQ(scratch.stats.occupied_cells, 0U);
}

TEST(LaserModel, ReusedScratchGivesTheSameGridAndDoesNotGrow) {
  // A realistic fan (a smooth scene with range noise) on the default local grid; the second build
  // must equal the first (no stale marks) and reuse the scratch buffers.
  const GridGeometry geo = local_grid_geometry(LocalGridParams{});
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.03);
  LaserScan s;
  for (int layer = 0; layer < 4; ++layer) {
    for (double a = -42.5; a <= 42.5; a += 0.25) {
      const double r = 25.0 + 15.0 * std::sin(3.0 * a * kDegToRad) + noise(rng);
      const double el = kLdmrsLayerElevationRad[static_cast<std::size_t>(layer)];
      s.points.push_back(point(r * std::cos(a * kDegToRad) * std::cos(el), r * std::sin(a * kDegToRad) * std::cos(el),
                               layer, 0, -r * std::sin(el)));
    }
  }
  EvidenceGrid g1(geo);
  EvidenceGrid g2(geo);
  LaserGridScratch scratch;
  const Pose3 pose = pose_from_xyzrpy(1.2, 0.0, 0.5, 0.0, 0.0, 0.0);
  build_laser_grid(s, pose, LaserModelParams{}, g1, scratch);
  const auto* hits = scratch.hit_epoch.data();
  const auto* rays = scratch.rays.data();
  const std::size_t free_cells = scratch.stats.free_cells;
  EXPECT_GT(free_cells, 1000U);
  EXPECT_GT(scratch.stats.occupied_cells, 100U);
  build_laser_grid(s, pose, LaserModelParams{}, g2, scratch);
  EXPECT_EQ(scratch.hit_epoch.data(), hits);
  EXPECT_EQ(scratch.rays.data(), rays);
  EXPECT_EQ(scratch.stats.free_cells, free_cells);
  EXPECT_EQ(render(g1), render(g2));
  // An empty scan afterwards gives an empty grid (nothing left over from the previous scans).
  build_laser_grid(LaserScan{}, pose, LaserModelParams{}, g2, scratch);
  EXPECT_EQ(scratch.stats.free_cells, 0U);
  for (std::size_t i = 0; i < g2.cells(); ++i) ASSERT_EQ(g2.at(i), kVacuous);
}

}  // namespace
}  // namespace evigrid
