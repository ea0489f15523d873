// The tiled global map and the temporal merge: resampling, saturation, conflict split and
// re-initialisation, layers, determinism (rules in global_map.hpp).
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "evigrid/global_map.hpp"
#include "evigrid/sensor_fusion.hpp"

namespace evigrid {
namespace {

using Rows = std::vector<std::string>;

constexpr float kLambda = 0.7F;
const Bba kO{0.0F, 0.0F, kLambda, 1.0F - kLambda};
const Bba kF{0.0F, kLambda, 0.0F, 1.0F - kLambda};

// A local grid from a literal: 'O' occupied, 'F' free, '.' vacuous; row iy = string iy, 1 m cells,
// origin (0, 0) in the vehicle frame.
EvidenceGrid local_from(const Rows& rows, double res = 1.0) {
  EvidenceGrid g(GridGeometry{res, 0.0, 0.0, static_cast<int>(rows[0].size()), static_cast<int>(rows.size()),
                              Frame::kVehicle});
  for (int iy = 0; iy < static_cast<int>(rows.size()); ++iy) {
    for (int ix = 0; ix < static_cast<int>(rows[0].size()); ++ix) {
      const char ch = rows[static_cast<std::size_t>(iy)][static_cast<std::size_t>(ix)];
      if (ch == 'O') g.set(CellIndex{ix, iy}, kO);
      if (ch == 'F') g.set(CellIndex{ix, iy}, kF);
    }
  }
  return g;
}

// World cells [gx0, gx0+w) × [gy0, gy0+h) of one layer, rendered like the literal above.
Rows world(const GlobalMap& map, std::int64_t gx0, std::int64_t gy0, int w, int h,
           MapLayer layer = MapLayer::kFused) {
  Rows rows;
  for (int y = 0; y < h; ++y) {
    std::string r;
    for (int x = 0; x < w; ++x) {
      const Bba m = map.at(WorldCell{gx0 + x, gy0 + y}, layer);
      r += m.occ > m.free ? 'O' : (m.free > m.occ ? 'F' : (m.omega == 1.0F ? '.' : '?'));
    }
    rows.push_back(r);
  }
  return rows;
}

GlobalMapParams unit_tiling(int tile_cells = 4) { return GlobalMapParams{1.0, tile_cells}; }

TEST(GlobalMap, TilesAreCreatedOnFirstTouchOnlyWhereThereIsEvidence) {
  GlobalMap map(unit_tiling(4));
  MergeReport report;
  // 8 × 2 local cells at world x ∈ [0, 8): evidence only in the first 3 columns → one tile.
  merge_into_global(map, local_from({"OFF.....", "FFF....."}), Pose2{0.0, 0.0, 0.0}, TemporalParams{},
                    MapLayer::kFused, report);
  EXPECT_EQ(map.tile_count(), 1U);
  EXPECT_EQ(report.tiles_created, 1U);
  EXPECT_EQ(report.cells.size(), 6U);
  ASSERT_EQ(report.tiles.size(), 1U);
  EXPECT_EQ(report.tiles[0], (TileCoord{0, 0}));
  // Negative coordinates land in negative tiles (floor, not truncation).
  merge_into_global(map, local_from({"O"}), Pose2{-0.5, -4.5, 0.0}, TemporalParams{}, MapLayer::kFused, report);
  EXPECT_EQ(report.tiles[0], (TileCoord{-1, -2}));
  EXPECT_EQ(map.tile_of(WorldCell{-1, -5}), (TileCoord{-1, -2}));
  EXPECT_EQ(map.index_in_tile(WorldCell{-1, -5}), 3U * 4U + 3U);
  EXPECT_EQ(map.at(WorldCell{-1, -5}), kO);
  EXPECT_EQ(map.tile_coords(), (std::vector<TileCoord>{{-1, -2}, {0, 0}}));
  EXPECT_EQ(map.tile_geometry(TileCoord{-1, -2}).origin_y_m, -8.0);
}

TEST(GlobalMap, ResamplingTakesTheLocalCellHoldingEachWorldCentre) {
  // Yaw +90°: vehicle x points along world y (east), vehicle y along world −x. Local cell (ix, iy)
  // covers vehicle [ix, ix+1) × [iy, iy+1) → world x ∈ (10 − iy − 1, 10 − iy], y ∈ [20 + ix, 21 + ix).
  const Rows local = {
      "OFF",
      "...",
      "F.O",
  };
  GlobalMap map(unit_tiling(8));
  MergeReport report;
  merge_into_global(map, local_from(local), Pose2{10.0, 20.0, std::numbers::pi / 2}, TemporalParams{},
                    MapLayer::kFused, report);
  // World rows are gy = 20..22 (vehicle x), columns gx = 7..9 (vehicle y reversed).
  EXPECT_EQ(world(map, 7, 20, 3, 3), (Rows{
                                         "F.O",
                                         "..F",
                                         "O.F",
                                     }));
  // A half-cell shift moves every world centre onto a local border: it belongs to the upper cell.
  GlobalMap shifted(unit_tiling(8));
  merge_into_global(shifted, local_from({"OF"}), Pose2{0.5, 0.5, 0.0}, TemporalParams{}, MapLayer::kFused, report);
  // World centre (0.5, 0.5) → local (0, 0): cell 0 ('O'); (1.5, 0.5) → local (1, 0): 'F'.
  EXPECT_EQ(world(shifted, 0, 0, 3, 1), (Rows{"OF."}));
}

TEST(GlobalMap, RepeatedEvidenceSaturatesAtTheCap) {
  GlobalMap map(unit_tiling());
  MergeReport report;
  TemporalParams p;
  p.mass_cap = 0.95F;
  for (int k = 0; k < 30; ++k) merge_into_global(map, local_from({"O"}), Pose2{}, p, MapLayer::kFused, report);
  const Bba m = map.at(WorldCell{0, 0});
  EXPECT_FLOAT_EQ(m.occ, 0.95F);
  EXPECT_NEAR(m.omega, 0.05F, 1e-6F);
  EXPECT_EQ(m.free, 0.0F);
  p.mass_cap = 1.0F;  // no cap: saturates to 1 (in float)
  GlobalMap uncapped(unit_tiling());
  for (int k = 0; k < 60; ++k) merge_into_global(uncapped, local_from({"O"}), Pose2{}, p, MapLayer::kFused, report);
  EXPECT_GT(uncapped.at(WorldCell{0, 0}).occ, 0.9999F);
}

TEST(GlobalMap, ConflictIsSplitIntoArrivedAndLeft) {
  TemporalParams p;  // cap 0.99, threshold 0.5
  Bba out;
  float arrived = 0;
  float left = 0;
  const Bba saturated_free{0.0F, 0.99F, 0.0F, 0.01F};
  EXPECT_TRUE(merge_cell(saturated_free, kO, p, out, arrived, left));
  EXPECT_FLOAT_EQ(arrived, 0.99F * 0.7F);
  EXPECT_EQ(left, 0.0F);
  EXPECT_EQ(out, kO);  // re-initialised from the new evidence
  const Bba saturated_occ{0.0F, 0.0F, 0.99F, 0.01F};
  EXPECT_TRUE(merge_cell(saturated_occ, kF, p, out, arrived, left));
  EXPECT_EQ(arrived, 0.0F);
  EXPECT_FLOAT_EQ(left, 0.99F * 0.7F);
  EXPECT_EQ(out, kF);
  // Agreeing evidence: Dempster, no conflict.
  EXPECT_FALSE(merge_cell(kO, kO, p, out, arrived, left));
  EXPECT_FLOAT_EQ(out.occ, 0.91F);
  EXPECT_FLOAT_EQ(out.omega, 0.09F);
  // Total conflict (certain F vs certain O) always re-initialises, whatever the threshold.
  TemporalParams never = p;
  never.conflict_threshold = 1.0F;
  const Bba certain_occ{0.0F, 0.0F, 1.0F, 0.0F};
  EXPECT_TRUE(merge_cell(Bba{0.0F, 1.0F, 0.0F, 0.0F}, certain_occ, never, out, arrived, left));
  EXPECT_EQ(out, saturate(certain_occ, never.mass_cap));
}

TEST(GlobalMap, ConflictThresholdDecidesBetweenCombiningAndReinitialising) {
  // One F observation then one O: K = 0.7 · 0.7 = 0.49.
  Bba out;
  float arrived = 0;
  float left = 0;
  TemporalParams p;
  p.conflict_threshold = 0.5F;
  EXPECT_FALSE(merge_cell(kF, kO, p, out, arrived, left));
  EXPECT_NEAR(out.free, 0.21F / 0.51F, 1e-6F);  // Dempster: F = O = 0.21/(1 − 0.49)
  EXPECT_NEAR(out.occ, 0.21F / 0.51F, 1e-6F);
  p.conflict_threshold = 0.45F;
  EXPECT_TRUE(merge_cell(kF, kO, p, out, arrived, left));
  EXPECT_EQ(out, kO);
}

TEST(GlobalMap, MinEvidenceLeavesWeakCellsUnmerged) {
  GlobalMap map(unit_tiling());
  MergeReport report;
  EvidenceGrid weak(GridGeometry{1.0, 0.0, 0.0, 2, 1, Frame::kVehicle});
  weak.set(std::size_t{0}, Bba{0.0F, 0.0F, 0.05F, 0.95F});
  weak.set(std::size_t{1}, Bba{0.0F, 0.0F, 0.0005F, 0.9995F});
  TemporalParams p;
  p.min_evidence = 1e-3F;
  merge_into_global(map, weak, Pose2{}, p, MapLayer::kFused, report);
  EXPECT_EQ(report.cells.size(), 1U);
  p.min_evidence = 0.1F;
  GlobalMap map2(unit_tiling());
  merge_into_global(map2, weak, Pose2{}, p, MapLayer::kFused, report);
  EXPECT_EQ(report.cells.size(), 0U);
  EXPECT_EQ(map2.tile_count(), 0U);
}

// A pedestrian crossing a free road, one cell every 3 frames, observed by a static sensor.
// Returns the world row after the last frame in each cell, then after the pedestrian left.
Rows crossing(float threshold) {
  GlobalMap map(unit_tiling(16));
  MergeReport report;
  TemporalParams p;
  p.conflict_threshold = threshold;
  for (int frame = 0; frame < 10; ++frame) {
    merge_into_global(map, local_from({"FFFFFFFF"}), Pose2{}, p, MapLayer::kFused, report);
  }
  Rows seen;
  for (int cell = 0; cell < 8; ++cell) {
    Rows scene = {"FFFFFFFF"};
    scene[0][static_cast<std::size_t>(cell)] = 'O';
    for (int frame = 0; frame < 3; ++frame) merge_into_global(map, local_from(scene), Pose2{}, p, MapLayer::kFused, report);
    seen.push_back(world(map, 0, 0, 8, 1)[0]);
  }
  merge_into_global(map, local_from({"FFFFFFFF"}), Pose2{}, p, MapLayer::kFused, report);
  seen.push_back(world(map, 0, 0, 8, 1)[0]);
  return seen;
}

TEST(GlobalMap, CrossingPedestrianLeavesNoOccupiedTrail) {
  EXPECT_EQ(crossing(0.5F), (Rows{
                                "OFFFFFFF",
                                "FOFFFFFF",
                                "FFOFFFFF",
                                "FFFOFFFF",
                                "FFFFOFFF",
                                "FFFFFOFF",
                                "FFFFFFOF",
                                "FFFFFFFO",
                                "FFFFFFFF",
                            }));
  // Without the re-initialisation (threshold 1: plain Dempster) the saturated free road outvotes
  // the pedestrian: it never shows up. The rule is what lets the map follow the scene.
  const Rows plain = crossing(1.0F);
  for (const std::string& r : plain) EXPECT_EQ(r, "FFFFFFFF");
}

TEST(GlobalMap, ArrivalIsReportedAsAChange) {
  GlobalMap map(unit_tiling(16));
  MergeReport report;
  for (int frame = 0; frame < 10; ++frame) {
    merge_into_global(map, local_from({"FFFF"}), Pose2{}, TemporalParams{}, MapLayer::kFused, report);
  }
  EXPECT_EQ(report.changed_cells, 0U);
  merge_into_global(map, local_from({"OFFF"}), Pose2{}, TemporalParams{}, MapLayer::kFused, report);
  EXPECT_EQ(world(map, 0, 0, 4, 1), (Rows{"OFFF"}));
  EXPECT_EQ(report.changed_cells, 1U);
  ASSERT_EQ(report.cells.size(), 4U);
  EXPECT_TRUE(report.cells[0].changed);
  EXPECT_GT(report.cells[0].arrived, 0.6F);
  EXPECT_EQ(report.cells[0].left, 0.0F);
  EXPECT_FALSE(report.cells[1].changed);
  EXPECT_EQ(report.cells[0].evidence, kO);
  EXPECT_EQ(report.cells[0].combined, kO);
}

TEST(GlobalMap, LayersAreIndependentAndConflictIsKeptForTheFusedLayer) {
  GlobalMap map(unit_tiling());
  MergeReport report;
  merge_into_global(map, local_from({"FF"}), Pose2{}, TemporalParams{}, MapLayer::kLaser, report);
  merge_into_global(map, local_from({"OO"}), Pose2{}, TemporalParams{}, MapLayer::kStereo, report);
  EXPECT_EQ(world(map, 0, 0, 2, 1, MapLayer::kLaser), (Rows{"FF"}));
  EXPECT_EQ(world(map, 0, 0, 2, 1, MapLayer::kStereo), (Rows{"OO"}));
  EXPECT_EQ(world(map, 0, 0, 2, 1, MapLayer::kFused), (Rows{".."}));
  for (int k = 0; k < 5; ++k) merge_into_global(map, local_from({"OO"}), Pose2{}, TemporalParams{}, MapLayer::kLaser, report);
  const MapTile* t = map.find_tile(TileCoord{0, 0});
  ASSERT_NE(t, nullptr);
  EXPECT_EQ(t->conflict_left[0], 0.0F);  // laser-layer conflict is not written to the planes
  EXPECT_EQ(t->conflict_arrived[0], 0.0F);
  merge_into_global(map, local_from({"FF"}), Pose2{}, TemporalParams{}, MapLayer::kFused, report);
  merge_into_global(map, local_from({"OO"}), Pose2{}, TemporalParams{}, MapLayer::kFused, report);
  EXPECT_FLOAT_EQ(t->conflict_arrived[0], 0.49F);
  EXPECT_EQ(t->conflict_left[0], 0.0F);
}

TEST(GlobalMap, MergeIsDeterministicAndVisitsTilesInOrder) {
  // A drive along a diagonal with turning poses across many tiles; two maps built from the same
  // frames are bit-identical and the report lists tiles ascending.
  auto run = [](GlobalMap& map) {
    MergeReport report;
    const EvidenceGrid local = local_from({"FFFFFFFFFFO", "FFFFFFFFFFO", "FFFFFFFFFFO", "...FFFF...."}, 0.4);
    for (int k = 0; k < 50; ++k) {
      merge_into_global(map, local, Pose2{0.37 * k, -0.21 * k, 0.05 * k}, TemporalParams{}, MapLayer::kFused, report);
      for (std::size_t i = 1; i < report.tiles.size(); ++i) EXPECT_LT(report.tiles[i - 1], report.tiles[i]);
    }
  };
  GlobalMap a(GlobalMapParams{0.4, 8});
  GlobalMap b(GlobalMapParams{0.4, 8});
  run(a);
  run(b);
  ASSERT_EQ(a.tile_coords(), b.tile_coords());
  EXPECT_GT(a.tile_count(), 4U);
  for (const TileCoord c : a.tile_coords()) {
    const MapTile& ta = *a.find_tile(c);
    const MapTile& tb = *b.find_tile(c);
    for (std::size_t i = 0; i < ta.fused.cells(); ++i) {
      ASSERT_EQ(ta.fused.at(i), tb.fused.at(i));
      ASSERT_EQ(ta.conflict_arrived[i], tb.conflict_arrived[i]);
    }
  }
}

TEST(GlobalMap, InsertTileIsHowALoaderRestoresTiles) {
  GlobalMap map(unit_tiling(4));
  MapTile& t = map.insert_tile(TileCoord{3, -1});
  EXPECT_EQ(t.fused.geometry(), map.tile_geometry(TileCoord{3, -1}));
  EXPECT_EQ(t.conflict_left.size(), 16U);
  t.fused.set(std::size_t{5}, kO);
  EXPECT_EQ(&map.insert_tile(TileCoord{3, -1}), &t);  // existing tile returned, not replaced
  EXPECT_EQ(map.at(WorldCell{13, -3}), kO);           // (13 − 12) + (−3 + 4)·4 = 5
}

// --- the hidden rule (laser free evidence vouches only for the scan planes) -------------------

TEST(GlobalMapHidden, LaserFreeRaysUnderADoorTheStereoSawDoNotClearIt) {
  // World cell (0, 0) is an open door: two stereo frames see it hidden from the laser, then ten
  // laser-only frames pass free rays under it (the camera no longer looks: no hidden plane).
  for (const bool rule : {true, false}) {
    GlobalMap map(unit_tiling(4));
    MergeReport report;
    const EvidenceGrid stereo = local_from({"O"});
    const std::vector<float> hidden{rule ? kLambda : 0.0F};
    for (int f = 0; f < 2; ++f) {
      merge_into_global(map, stereo, Pose2{}, TemporalParams{}, MapLayer::kFused, report, hidden);
    }
    for (int f = 0; f < 10; ++f) {
      merge_into_global(map, local_from({"F"}), Pose2{}, TemporalParams{}, MapLayer::kFused, report);
    }
    const Bba m = map.at(WorldCell{0, 0});
    if (rule) {
      // h = 1 − 0.3² = 0.91: each free ray brings F 0.063, far below the conflict threshold.
      EXPECT_FLOAT_EQ(map.find_tile(TileCoord{0, 0})->hidden[0], 0.91F);
      EXPECT_GT(m.occ, 0.5F) << "the door survives the laser";
      EXPECT_GT(m.occ, m.free);
    } else {
      EXPECT_GT(m.free, m.occ) << "without the rule the laser clears the door";
    }
  }
}

TEST(GlobalMapHidden, BeliefDecaysWhenTheCameraSeesTheCellEmptyAndIsKeptOutOfView) {
  GlobalMap map(unit_tiling(4));
  MergeReport report;
  TemporalParams tp;
  tp.hidden_decay = 0.5F;
  merge_into_global(map, local_from({"OO"}), Pose2{}, tp, MapLayer::kFused, report, std::vector<float>{0.8F, 0.8F});
  const MapTile* t = map.find_tile(TileCoord{0, 0});
  ASSERT_NE(t, nullptr);
  EXPECT_FLOAT_EQ(t->hidden[0], 0.8F);
  EXPECT_FLOAT_EQ(t->hidden[1], 0.8F);
  // Cell 0 in view and empty (0), cell 1 out of view: 0.8 → 0.4, and kept at 0.8.
  merge_into_global(map, local_from({"FF"}), Pose2{}, tp, MapLayer::kFused, report,
                    std::vector<float>{0.0F, kOutOfStereoView});
  EXPECT_FLOAT_EQ(t->hidden[0], 0.4F);
  EXPECT_FLOAT_EQ(t->hidden[1], 0.8F);
  // The free evidence of that merge was discounted by the updated belief: F 0.7·0.6 = 0.42 at
  // cell 0, 0.7·0.2 = 0.14 at cell 1 (the report holds the evidence as merged).
  ASSERT_EQ(report.cells.size(), 2U);
  EXPECT_FLOAT_EQ(report.cells[0].evidence.free, 0.42F);
  EXPECT_FLOAT_EQ(report.cells[1].evidence.free, 0.14F);
  // Other layers keep no belief and discount nothing.
  merge_into_global(map, local_from({"F"}), Pose2{}, tp, MapLayer::kLaser, report, std::vector<float>{1.0F});
  EXPECT_FLOAT_EQ(report.cells[0].evidence.free, kLambda);
  EXPECT_FLOAT_EQ(t->hidden[0], 0.4F);
}

TEST(GlobalMapHidden, AnObstacleThatLeavesIsReleased) {
  // A far pedestrian (hidden from the laser) stands in cell 0, then walks away: the camera sees
  // the cell empty, the belief halves each frame, the laser's free rays regain their weight and
  // clear the cell.
  GlobalMap map(unit_tiling(4));
  MergeReport report;
  for (int f = 0; f < 3; ++f) {
    merge_into_global(map, local_from({"O"}), Pose2{}, TemporalParams{}, MapLayer::kFused, report,
                      std::vector<float>{kLambda});
  }
  bool released = false;
  for (int f = 0; f < 20 && !released; ++f) {
    merge_into_global(map, local_from({"F"}), Pose2{}, TemporalParams{}, MapLayer::kFused, report,
                      std::vector<float>{0.0F});
    released = map.at(WorldCell{0, 0}).free > map.at(WorldCell{0, 0}).occ;
  }
  EXPECT_TRUE(released);
  EXPECT_LT(map.find_tile(TileCoord{0, 0})->hidden[0], 0.1F);
}

TEST(GlobalMapHidden, AHiddenObstacleSeenAfterTheLaserClearedItsCellTakesBackThatFreeMass) {
  // A parked car far ahead: the rising laser planes pass over its roof and clear its cell (F 0.99)
  // before the camera, from nearer, sees it under the band: eight frames of the camera's
  // α-discounted m(O) 0.25, hidden. The laser's earlier free mass vouched for the band only.
  EvidenceGrid camera(GridGeometry{1.0, 0.0, 0.0, 1, 1, Frame::kVehicle});
  camera.set(std::size_t{0}, Bba{0.0F, 0.0F, 0.25F, 0.75F});
  const auto run = [&](bool retract, float hidden_mass) {
    GlobalMap map(unit_tiling(4));
    MergeReport report;
    TemporalParams tp;
    tp.hidden_retracts_free = retract;
    for (int f = 0; f < 10; ++f) merge_into_global(map, local_from({"F"}), Pose2{}, tp, MapLayer::kFused, report);
    EXPECT_FLOAT_EQ(map.at(WorldCell{0, 0}).free, 0.99F);
    for (int f = 0; f < 8; ++f) {
      merge_into_global(map, camera, Pose2{}, tp, MapLayer::kFused, report, std::vector<float>{hidden_mass});
    }
    return map.at(WorldCell{0, 0});
  };
  // Taken back (each frame keeps 0.75 of the cell's free mass, then Dempster's rule): the camera's
  // evidence holds the cell.
  const Bba taken = run(true, 0.25F);
  EXPECT_LT(taken.free, 0.05F);
  EXPECT_GT(taken.occ, 0.5F);
  // Kept (hidden_retracts_free off): the conflict of each frame is normalised away, the cell stays free.
  const Bba kept = run(false, 0.25F);
  EXPECT_GT(kept.free, 0.85F);
  EXPECT_LT(kept.occ, 0.1F);
  // Evidence in the band (hidden plane 0: the laser could have seen it) takes nothing back: laser
  // and camera are independent and Dempster's rule weighs them.
  const Bba in_band = run(true, 0.0F);
  EXPECT_FLOAT_EQ(in_band.free, kept.free);
  EXPECT_FLOAT_EQ(in_band.occ, kept.occ);
}

// --- camera frames are not independent (stereo_independence) --------------------------------

// A stereo-only SG' cell with m(O) = o and the plane that says so.
EvidenceGrid camera_cell(float o) {
  EvidenceGrid g(GridGeometry{1.0, 0.0, 0.0, 1, 1, Frame::kVehicle});
  g.set(std::size_t{0}, Bba{0.0F, 0.0F, o, 1.0F - o});
  return g;
}

TemporalParams with_independence(float gamma) {
  TemporalParams p;
  p.stereo_independence = gamma;
  return p;
}

TEST(CameraFrames, IndependenceOneIsExactlyDempster) {
  const TemporalParams p = with_independence(1.0F);
  const Bba weak_o{0.0F, 0.0F, 0.2F, 0.8F};
  const Bba mixed{0.0F, 0.3F, 0.4F, 0.3F};
  for (const Bba& prior : {kVacuous, kO, kF, mixed, weak_o}) {
    for (const Bba& ev : {weak_o, mixed, kO}) {
      Bba a;
      Bba b;
      float arrived_a = 0;
      float left_a = 0;
      float arrived_b = 0;
      float left_b = 0;
      float c = 0.5F;
      EXPECT_EQ(merge_cell(prior, ev, p, a, arrived_a, left_a),
                merge_cell(prior, ev, ev.occ, c, p, b, arrived_b, left_b));
      EXPECT_EQ(a, b);
      EXPECT_EQ(c, 0.5F) << "gamma = 1 keeps no camera weight";
    }
  }
}

TEST(CameraFrames, TheCautiousRuleDoesNotCountARepeatedFrameAgain) {
  // 200 camera frames each putting m(O) = 0.2 in the same cell: Dempster makes it certain (the
  // cap), the cautious rule keeps what one frame said; gamma in between grows slower than Dempster.
  const EvidenceGrid frame = camera_cell(0.2F);
  const std::vector<float> occ{0.2F};
  std::vector<float> end;
  for (const float gamma : {0.0F, 0.02F, 1.0F}) {
    GlobalMap map(unit_tiling());
    MergeReport report;
    for (int f = 0; f < 200; ++f) {
      merge_into_global(map, frame, Pose2{}, with_independence(gamma), MapLayer::kFused, report, {}, occ);
      merge_into_global(map, frame, Pose2{}, with_independence(gamma), MapLayer::kStereo, report);
    }
    EXPECT_FLOAT_EQ(map.at(WorldCell{0, 0}, MapLayer::kFused).occ, map.at(WorldCell{0, 0}, MapLayer::kStereo).occ)
        << "the stereo-only layer follows the same rule, gamma " << gamma;
    end.push_back(map.at(WorldCell{0, 0}).occ);
  }
  EXPECT_NEAR(end[0], 0.2F, 1e-5F);
  // gamma 0.02: c = 0.8^(1 + 0.02·199), m(O) = 1 − c.
  EXPECT_NEAR(end[1], 1.0F - std::pow(0.8F, 1.0F + 0.02F * 199.0F), 1e-4F);
  EXPECT_FLOAT_EQ(end[2], 0.99F);
}

TEST(CameraFrames, CameraFreeEvidenceCountsByItsSimpleSupports) {
  // Camera frames with free evidence too (stereo.model.free_space): {F 0.3, O 0.4, Ω 0.3} is
  // F^(3/6) ⊕ O^(3/7). Under the cautious rule a repeated frame leaves the occupied weight at one
  // frame's 3/7 while Dempster's rule multiplies the free weights (0.5^n); taking 1 − m(O) = 0.6
  // as the camera's weight would instead shrink the occupied weight by 5/7 per frame.
  const Bba camera{0.0F, 0.3F, 0.4F, 0.3F};
  EvidenceGrid frame(GridGeometry{1.0, 0.0, 0.0, 1, 1, Frame::kVehicle});
  frame.set(std::size_t{0}, camera);
  const auto occ_weight = [](const Bba& m) { return m.omega / (m.occ + m.omega); };
  const auto free_weight = [](const Bba& m) { return m.omega / (m.free + m.omega); };
  for (const MapLayer layer : {MapLayer::kFused, MapLayer::kStereo}) {
    GlobalMap map(unit_tiling());
    MergeReport report;
    for (int f = 1; f <= 4; ++f) {
      if (layer == MapLayer::kFused) {
        merge_into_global(map, frame, Pose2{}, with_independence(0.0F), layer, report, {}, std::vector<float>{camera.occ},
                          std::vector<float>{camera.free});
      } else {
        merge_into_global(map, frame, Pose2{}, with_independence(0.0F), layer, report);
      }
      const Bba cell = map.at(WorldCell{0, 0}, layer);
      EXPECT_NEAR(occ_weight(cell), 3.0F / 7.0F, 1e-5F) << "frame " << f;
      EXPECT_NEAR(free_weight(cell), std::pow(0.5F, static_cast<float>(f)), 1e-5F) << "frame " << f;
    }
  }
}

TEST(CameraFrames, AStrongerFrameRaisesTheCellAndAWeakerOneLeavesIt) {
  GlobalMap map(unit_tiling());
  MergeReport report;
  const TemporalParams p = with_independence(0.0F);
  const std::vector<float> frames{0.2F, 0.6F, 0.2F, 0.6F};
  const std::vector<float> expected{0.2F, 0.6F, 0.6F, 0.6F};
  for (std::size_t f = 0; f < frames.size(); ++f) {
    merge_into_global(map, camera_cell(frames[f]), Pose2{}, p, MapLayer::kFused, report, {},
                      std::vector<float>{frames[f]});
    EXPECT_NEAR(map.at(WorldCell{0, 0}).occ, expected[f], 1e-5F) << "frame " << f;
  }
  EXPECT_NEAR(map.find_tile(TileCoord{0, 0})->camera[0], 0.4F, 1e-6F);
}

TEST(CameraFrames, LaserScansStillAccumulateAndCombineWithTheCamera) {
  GlobalMap map(unit_tiling());
  MergeReport report;
  const TemporalParams p = with_independence(0.0F);
  // Two laser-only hits: Dempster, 1 − 0.3² = 0.91.
  merge_into_global(map, local_from({"O"}), Pose2{}, p, MapLayer::kFused, report, {}, std::vector<float>{0.0F});
  merge_into_global(map, local_from({"O"}), Pose2{}, p, MapLayer::kFused, report);
  EXPECT_NEAR(map.at(WorldCell{0, 0}).occ, 0.91F, 1e-5F);
  // A frame with the laser (0.7) and the camera (0.5) together, FG = 1 − 0.3·0.5 = 0.85: both count
  // once (1 − 0.09·0.15), and the same camera frame again adds the laser only.
  const Bba fg = dempster(kO, Bba{0.0F, 0.0F, 0.5F, 0.5F}).m;
  EvidenceGrid both(GridGeometry{1.0, 0.0, 0.0, 1, 1, Frame::kVehicle});
  both.set(std::size_t{0}, fg);
  merge_into_global(map, both, Pose2{}, p, MapLayer::kFused, report, {}, std::vector<float>{0.5F});
  EXPECT_NEAR(map.at(WorldCell{0, 0}).occ, 1.0F - 0.09F * 0.15F, 1e-5F);
  merge_into_global(map, both, Pose2{}, p, MapLayer::kFused, report, {}, std::vector<float>{0.5F});
  EXPECT_NEAR(map.at(WorldCell{0, 0}).occ, std::min(0.99F, 1.0F - 0.09F * 0.15F * 0.3F), 1e-5F);
}

TEST(CameraFrames, FreeEvidenceAndTheConflictTestAreUnchanged) {
  // A camera ghost (m(O) 0.3, one frame's worth under the cautious rule) is cleared by laser free
  // rays as fast as under Dempster; a strong contrary observation still re-initialises the cell
  // and restarts its camera weight.
  for (const float gamma : {0.0F, 1.0F}) {
    GlobalMap map(unit_tiling());
    MergeReport report;
    const TemporalParams p = with_independence(gamma);
    merge_into_global(map, camera_cell(0.3F), Pose2{}, p, MapLayer::kFused, report, {}, std::vector<float>{0.3F});
    merge_into_global(map, local_from({"F"}), Pose2{}, p, MapLayer::kFused, report);
    EXPECT_GT(map.at(WorldCell{0, 0}).free, map.at(WorldCell{0, 0}).occ) << "gamma " << gamma;
  }
  GlobalMap map(unit_tiling());
  MergeReport report;
  const TemporalParams p = with_independence(0.0F);
  for (int f = 0; f < 5; ++f) merge_into_global(map, local_from({"F"}), Pose2{}, p, MapLayer::kFused, report);
  merge_into_global(map, camera_cell(0.7F), Pose2{}, p, MapLayer::kFused, report, {}, std::vector<float>{0.7F});
  EXPECT_EQ(report.changed_cells, 1U) << "an arrival on a free cell is still a change";
  EXPECT_NEAR(map.at(WorldCell{0, 0}).occ, 0.7F, 1e-6F);
  EXPECT_NEAR(map.find_tile(TileCoord{0, 0})->camera[0], 0.3F, 1e-6F);
}

}  // namespace
}  // namespace evigrid
