// The core fusion and map stages together: the map stage hands the temporal merge the camera's
// share of each fused cell (SG' from the fusion stage), so temporal.stereo_independence reaches the
// fused and stereo-only layers (global_map.hpp), while the laser-only layer stays Dempster's.
#include <algorithm>
#include <vector>

#include <gtest/gtest.h>

#include "evigrid/local_grid.hpp"
#include "evigrid/sensor_fusion.hpp"
#include "pipeline/core_stages.hpp"
#include "pipeline/frame_unit.hpp"

namespace evigrid {
namespace {

struct Layers {
  Bba fused;
  Bba stereo;
  Bba laser;
};

// 40 frame units, each with the same stereo frame (m(O) = 0.7 in the cell 20.2 m ahead: α_c ≈ 0.5, so
// SG' m(O) ≈ 0.35) and, in every other unit, a laser scan hitting the cell 15 m ahead.
Layers drive(float stereo_independence, Layers* laser_cell = nullptr) {
  const GridGeometry g = local_grid_geometry(LocalGridParams{});
  pipeline::MapStageParams mp;
  mp.temporal.stereo_independence = stereo_independence;
  pipeline::CoreMapStage map(mp);
  const pipeline::CoreFusionStage fusion(FusionParams{}, g);
  pipeline::FrameUnit u(g);
  u.origin = LocalOrigin{5'735'000.0, 620'000.0};
  u.reference_pose = Pose3::Identity();
  const auto far = g.cell_of(20.2, 0.2);
  const auto near = g.cell_of(15.2, 0.2);
  EXPECT_TRUE(far && near);
  for (int f = 0; f < 40; ++f) {
    u.has_stereo = true;
    u.has_laser = f % 2 == 0;
    u.stereo_grid = EvidenceGrid(g);
    u.stereo_grid.set(*far, Bba{0.0F, 0.0F, 0.7F, 0.3F});
    u.laser_grid = EvidenceGrid(g);
    if (u.has_laser) u.laser_grid.set(*near, Bba{0.0F, 0.0F, 0.7F, 0.3F});
    std::fill_n(u.stereo_hidden_plane().begin(), g.cells(), 0.0F);
    fusion.fuse(u.has_laser ? &u.laser_grid : nullptr, &u.stereo_grid, u.stereo_hidden_plane(), u.stereo_discounted,
                u.fused_grid, u.conflict_plane(), u.fused_hidden_plane());
    u.reference_stamp = from_micros(1'000'000 + f * 62'500LL);
    map.merge(u);
  }
  const GlobalMap& m = map.map();
  const WorldCell wf = m.cell_of(20.2, 0.2);
  const WorldCell wn = m.cell_of(15.2, 0.2);
  if (laser_cell != nullptr) {
    *laser_cell = Layers{m.at(wn, MapLayer::kFused), m.at(wn, MapLayer::kStereo), m.at(wn, MapLayer::kLaser)};
  }
  return Layers{m.at(wf, MapLayer::kFused), m.at(wf, MapLayer::kStereo), m.at(wf, MapLayer::kLaser)};
}

TEST(CoreStages, StereoIndependenceReachesTheFusedAndStereoLayers) {
  Layers laser_dempster;
  Layers laser_cautious;
  const Layers dempster = drive(1.0F, &laser_dempster);
  const Layers cautious = drive(0.0F, &laser_cautious);
  // Dempster's rule: 40 copies of one frame become certain (the cap) in both camera layers.
  EXPECT_FLOAT_EQ(dempster.fused.occ, 0.99F);
  EXPECT_FLOAT_EQ(dempster.stereo.occ, 0.99F);
  // Cautious: the fused cell holds one frame's α_c-discounted mass, the stereo-only cell one
  // frame's undiscounted mass.
  EXPECT_NEAR(cautious.fused.occ, 0.7 * 10.0 / 20.2, 1e-5);  // α_c = 10 m / distance to the cell centre
  EXPECT_NEAR(cautious.stereo.occ, 0.7F, 1e-5F);
  // The laser's 20 scans accumulate under either rule, in the fused and the laser-only layer.
  EXPECT_FLOAT_EQ(laser_cautious.fused.occ, 0.99F);
  EXPECT_EQ(laser_cautious.laser, laser_dempster.laser);
  EXPECT_FLOAT_EQ(laser_cautious.laser.occ, 0.99F);
}

}  // namespace
}  // namespace evigrid
