// The life-long layer's rules (lifelong.hpp) as literal grids: each scene is a row of world cells
// observed frame after frame at 12.5 Hz through the temporal merge, and the expected states are
// written '.' U, 'f' CF, 'u' CU, 'o' CO, '#' FO.
#include <cstdint>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "evigrid/global_map.hpp"
#include "evigrid/lifelong.hpp"

namespace evigrid {
namespace {

constexpr std::int64_t kFrameUs = 80'000;  // 12.5 Hz

class Scenario {
 public:
  explicit Scenario(LifelongParams p = {}) : params(p), map_(GlobalMapParams{1.0, 16}), layer_(GlobalMapParams{1.0, 16}) {}

  // One frame: `scene` ('O' occupied, 'F' free, '.' nothing; weak 'w' = m(O) 0.3) seen from a
  // vehicle whose local grid starts at world x = x0_m, at speed_mps.
  void step(const std::string& scene, double speed_mps, double x0_m = 0.0, std::int64_t dt_us = kFrameUs) {
    EvidenceGrid g(GridGeometry{1.0, 0.0, 0.0, static_cast<int>(scene.size()), 1, Frame::kVehicle});
    for (std::size_t i = 0; i < scene.size(); ++i) {
      if (scene[i] == 'O') g.set(i, Bba{0.0F, 0.0F, 0.7F, 0.3F});
      if (scene[i] == 'F') g.set(i, Bba{0.0F, 0.7F, 0.0F, 0.3F});
      if (scene[i] == 'w') g.set(i, Bba{0.0F, 0.0F, 0.3F, 0.7F});
    }
    t_us_ += dt_us;
    merge_into_global(map_, g, Pose2{x0_m, 0.0, 0.0}, TemporalParams{}, MapLayer::kFused, report_);
    layer_.update(report_, from_micros(t_us_), speed_mps, params);
  }
  void repeat(int n, const std::string& scene, double speed_mps) {
    for (int k = 0; k < n; ++k) step(scene, speed_mps);
  }
  [[nodiscard]] std::string states(int cells) const {
    std::string r;
    for (int gx = 0; gx < cells; ++gx) r += ".fuo#"[static_cast<int>(layer_.state_at(WorldCell{gx, 0}, params))];
    return r;
  }
  LifelongLayer& layer() { return layer_; }

  LifelongParams params;

 private:
  GlobalMap map_;
  LifelongLayer layer_;
  MergeReport report_;
  std::int64_t t_us_ = 1'600'000'000'000'000;
};

LifelongParams test_params() {
  LifelongParams p;
  p.accumulator_s = 1.0;
  p.accumulator_decay = 1.0;
  p.release_s = 0.3;
  p.timeout_s = 3.0;
  p.timeout_min_rate = 0.25;
  p.reference_speed_mps = 3.0;
  p.max_slot_s = 0.5;
  p.min_mass = 0.5F;
  return p;
}

TEST(LifelongLayer, StableWallBecomesFixedAfterTheAccumulator) {
  Scenario s(test_params());
  s.step("FFFO", 5.0);  // first slot: dt = 0, the accumulator starts at 0
  EXPECT_EQ(s.states(5), "fffo.");
  s.repeat(12, "FFFO", 5.0);  // 12 slots of 0.08 s = 0.96 s < 1.0 s
  EXPECT_EQ(s.states(5), "fffo.");
  s.step("FFFO", 5.0);  // 1.04 s
  EXPECT_EQ(s.states(5), "fff#.");
  // A longer accumulator takes longer.
  LifelongParams slow = test_params();
  slow.accumulator_s = 2.0;
  Scenario s2(slow);
  s2.repeat(14, "FFFO", 5.0);
  EXPECT_EQ(s2.states(4), "fffo");
}

TEST(LifelongLayer, CrossingPedestrianPassesThroughCoAndLeavesCfNeverFo) {
  Scenario s(test_params());
  s.repeat(10, "FFFFFFFF", 5.0);
  for (int cell = 0; cell < 8; ++cell) {
    std::string scene = "FFFFFFFF";
    scene[static_cast<std::size_t>(cell)] = 'O';
    for (int k = 0; k < 5; ++k) {  // 0.4 s per cell: a pedestrian at 2.5 m/s over 1 m cells
      s.step(scene, 5.0);
      std::string expected = "ffffffff";
      expected[static_cast<std::size_t>(cell)] = 'o';
      ASSERT_EQ(s.states(8), expected) << "cell " << cell << " frame " << k;
    }
  }
  s.step("FFFFFFFF", 5.0);
  EXPECT_EQ(s.states(8), "ffffffff");
  // Left unobserved for longer than the timeout, the free road reads CU.
  s.repeat(40, "", 5.0);  // 3.2 s
  EXPECT_EQ(s.states(8), "uuuuuuuu");
}

TEST(LifelongLayer, OccupiedCellWithoutNewsTimesOutToUnknown) {
  Scenario s(test_params());
  s.repeat(5, "FO", 5.0);
  EXPECT_EQ(s.states(2), "fo");
  s.repeat(37, "", 5.0);  // 2.96 s
  EXPECT_EQ(s.states(2), "fo");
  s.step("", 5.0);  // 3.04 s
  EXPECT_EQ(s.states(2), "u.");
}

TEST(LifelongLayer, RegionLeftBehindGoesFromCfToCu) {
  // The vehicle advances 1 m per frame and sees the 4 cells ahead of it: cell gx is last seen at
  // frame gx. Timeout 0.4 s = 5 frames at full speed factor.
  LifelongParams p = test_params();
  p.timeout_s = 0.4;
  Scenario s(p);
  for (int k = 0; k <= 19; ++k) s.step("FFFF", 12.5, k);
  EXPECT_EQ(s.states(24), "uuuuuuuuuuuuuuufffffff" "f.");
  // Standing still (timeout clock at timeout_min_rate = 0.25), the same frames age 4× slower:
  // only cells older than 20 frames would read CU, none here.
  Scenario still(p);
  for (int k = 0; k <= 19; ++k) still.step("FFFF", 0.0, k);
  EXPECT_EQ(still.states(24), "fffffffffffffffffffffff.");
  // timeout_min_rate 1: the timeout ignores the speed.
  p.timeout_min_rate = 1.0;
  Scenario flat(p);
  for (int k = 0; k <= 19; ++k) flat.step("FFFF", 0.0, k);
  EXPECT_EQ(flat.states(24), "uuuuuuuuuuuuuuufffffff" "f.");
}

TEST(LifelongLayer, StandingStillBesideAWaitingPedestrianNeverMakesItFixed) {
  Scenario s(test_params());
  s.repeat(250, "FFOF", 0.0);  // 20 s stopped next to the pedestrian
  EXPECT_EQ(s.states(4), "ffof");
  // Once the vehicle drives on, a pedestrian still standing there is seen long enough: FO.
  s.repeat(14, "FFOF", 5.0);
  EXPECT_EQ(s.states(4), "ff#f");
}

TEST(LifelongLayer, AccumulatorScalesWithSpeedBelowTheReferenceSpeed) {
  // Half the reference speed: half the accumulator gain, twice the frames (1.0 s / 0.04 s = 25).
  Scenario s(test_params());
  s.repeat(25, "O", 1.5);  // 24 slots of gain 0.04 = 0.96
  EXPECT_EQ(s.states(1), "o");
  s.step("O", 1.5);
  EXPECT_EQ(s.states(1), "#");
  // A higher reference speed slows it further.
  LifelongParams p = test_params();
  p.reference_speed_mps = 6.0;
  Scenario s2(p);
  s2.repeat(26, "O", 1.5);
  EXPECT_EQ(s2.states(1), "o");
}

TEST(LifelongLayer, ParkedCarThatDrivesAwayStopsBeingFixed) {
  Scenario s(test_params());
  s.repeat(20, "FOOF", 5.0);
  EXPECT_EQ(s.states(4), "f##f");
  // One spurious free observation does not release it.
  s.step("FFOF", 5.0);
  EXPECT_EQ(s.states(4), "f##f");
  s.repeat(3, "FOOF", 5.0);
  EXPECT_EQ(s.states(4), "f##f");
  // The car leaves while the vehicle waits (speed 0): release_s = 0.3 s of free evidence.
  s.repeat(3, "FFFF", 0.0);  // 0.24 s
  EXPECT_EQ(s.states(4), "f##f");
  s.step("FFFF", 0.0);  // 0.32 s
  EXPECT_EQ(s.states(4), "ffff");
  // A longer release time holds FO longer.
  LifelongParams p = test_params();
  p.release_s = 1.0;
  Scenario s2(p);
  s2.repeat(20, "O", 5.0);
  s2.repeat(8, "F", 0.0);
  EXPECT_EQ(s2.states(1), "#");
}

TEST(LifelongLayer, FlickeringWallEdgeStillBecomesFixedThanksToTheDecay) {
  // A wall-edge cell seen occupied three frames out of four: the free frames only decay the
  // accumulator. With a fast decay the count never builds up.
  auto reaches_fo = [](double decay) {
    LifelongParams p = test_params();
    p.accumulator_decay = decay;
    Scenario s(p);
    for (int k = 0; k < 100; ++k) {
      s.step(k % 4 == 3 ? "F" : "O", 5.0);
      if (s.states(1) == "#") return true;
    }
    return false;
  };
  EXPECT_TRUE(reaches_fo(0.5));
  EXPECT_FALSE(reaches_fo(20.0));
}

TEST(LifelongLayer, WallEdgeFlippingWithConflictKeepsItsCount) {
  // A wall-edge cell hit three scans, then crossed two (its hit landed in the neighbour): each flip
  // conflicts beyond the temporal threshold (0.97·0.7 and 0.91·0.7 > 0.5), so the merge
  // re-initialises the cell, "left" then "arrived". The arrival does not reset the count: per
  // period it gains 3 slots and decays 2, and the cell becomes FO (a reset on arrival capped the
  // count at 3 slots, 0.24 s, and the wall edge never became fixed).
  Scenario s(test_params());
  bool fixed = false;
  for (int k = 0; k < 100 && !fixed; ++k) {
    s.step(k % 5 < 3 ? "O" : "F", 5.0);
    fixed = s.states(1) == "#";
  }
  EXPECT_TRUE(fixed);
}

TEST(LifelongLayer, LongGapsCountAsOneMaxCellGap) {
  // A gap in the data and a cell out of view both count max_cell_gap_s (0.25 s), not 10 s.
  LifelongParams p = test_params();
  Scenario s(p);
  s.step("O", 5.0);
  s.step("O", 5.0, 0.0, 10'000'000);  // 10 s later: counts 0.25 s
  EXPECT_EQ(s.states(1), "o");
  p.max_cell_gap_s = 2.0;
  p.max_slot_s = 2.0;
  Scenario s2(p);
  s2.step("O", 5.0);
  s2.step("O", 5.0, 0.0, 10'000'000);  // counts 2 s >= accumulator 1 s
  EXPECT_EQ(s2.states(1), "#");
}

TEST(LifelongLayer, CellSeenInOneUnitOfThreeCountsTheTimeItWasInView) {
  // Cell 1 is held by the fused map only in every third frame unit (one sensor of two sees it,
  // as the right facade on the default drive); cell 0 is seen in every unit. Both are in view the
  // same time, so both become FO after 1.0 s of observation: cell 1 counts 0.24 s per observation
  // (the time since its previous one), not the unit slot of 0.08 s.
  Scenario s(test_params());
  std::string fo_at_frame;
  for (int k = 0; k < 18; ++k) {
    s.step(k % 3 == 0 ? "OO" : "O", 5.0);
    fo_at_frame += s.states(2)[1];
  }
  // Observations of cell 1 at frames 0, 3, 6, 9, 12, 15: 0, 0.24, 0.48, 0.72, 0.96, 1.20 s.
  EXPECT_EQ(fo_at_frame, "oooooooooooooo" "o###");
  EXPECT_EQ(s.states(2), "##");
  // Unit slots (the rule before): 5 observations of 0.08 s = 0.4 s, nowhere near 1.0 s.
  // Beyond max_cell_gap_s a gap counts only the cap: seen in one unit of five (0.4 s apart) with
  // a cap of 0.25 s, the cell needs 4 counted gaps after its first: frame 20.
  Scenario t(test_params());
  std::string t_states;
  for (int k = 0; k < 25; ++k) {
    t.step(k % 5 == 0 ? "OO" : "O", 5.0);
    t_states += t.states(2)[1];
  }
  EXPECT_EQ(t_states, "oooooooooooooooooooo" "#####");
}

TEST(LifelongLayer, StandingStillTheObservedTimeCountsNothing) {
  // The per-cell observed time is speed-scaled like before: a cell seen in one unit of three
  // beside a stopped vehicle for 20 s stays CO, and becomes FO once the vehicle drives.
  Scenario s(test_params());
  int frame = 0;
  auto run = [&](int n, double speed_mps) {
    for (int k = 0; k < n; ++k, ++frame) s.step(frame % 3 == 0 ? "FO" : "F", speed_mps);
  };
  run(250, 0.0);  // frames 0-249, cell 1 last seen at 249
  EXPECT_EQ(s.states(2), "fo");
  run(12, 5.0);  // seen at 252, 255, 258, 261: 4 x 0.24 s = 0.96 s
  EXPECT_EQ(s.states(2), "fo");
  run(3, 5.0);  // 264: 1.20 s
  EXPECT_EQ(s.states(2), "f#");
}

TEST(LifelongLayer, WeakEvidenceCountsOnlyAboveMinMass) {
  Scenario s(test_params());  // min_mass 0.5
  s.step("w", 5.0);           // GG m(O) = 0.3
  EXPECT_EQ(s.states(1), ".");
  s.step("w", 5.0);  // 0.51
  EXPECT_EQ(s.states(1), "o");
  LifelongParams p = test_params();
  p.min_mass = 0.2F;
  Scenario s2(p);
  s2.step("w", 5.0);
  EXPECT_EQ(s2.states(1), "o");
}

TEST(LifelongLayer, ApplyTimeoutsWritesWhatEffectiveStateReads) {
  LifelongParams p = test_params();
  p.timeout_s = 0.4;
  Scenario s(p);
  for (int k = 0; k <= 19; ++k) s.step(k % 3 == 0 ? "FFOF" : "FFFF", 12.5, k);
  const std::string before = s.states(24);
  s.layer().apply_timeouts(p);
  EXPECT_EQ(s.states(24), before);
  s.layer().for_each_tile([&](const LifelongTile& t) {
    for (std::size_t i = 0; i < t.state.size(); ++i) {
      ASSERT_EQ(static_cast<LifelongState>(t.state[i]), s.layer().effective_state(t, i, p));
    }
  });
}

TEST(LifelongLayer, RestoredTilesAndClockContinueLikeAnUninterruptedRun) {
  // What map persistence relies on: copying every tile (insert_tile) and the clock (set_clock)
  // gives a layer that evolves bit-identically.
  const LifelongParams p = test_params();
  GlobalMap map(GlobalMapParams{1.0, 4});
  LifelongLayer a(GlobalMapParams{1.0, 4});
  MergeReport report;
  EvidenceGrid g(GridGeometry{1.0, 0.0, 0.0, 6, 1, Frame::kVehicle});
  auto merge_frame = [&](int k) {
    for (std::size_t i = 0; i < 6; ++i) {
      g.set(i, (static_cast<int>(i) + k) % 5 == 0 ? Bba{0.0F, 0.0F, 0.7F, 0.3F} : Bba{0.0F, 0.7F, 0.0F, 0.3F});
    }
    merge_into_global(map, g, Pose2{0.5 * k, 0.0, 0.0}, TemporalParams{}, MapLayer::kFused, report);
  };
  auto speed = [](int k) { return k % 7 == 0 ? 0.0 : 4.0; };
  auto stamp = [](int k) { return from_micros(1'000'000 + k * kFrameUs); };
  for (int k = 0; k < 30; ++k) {
    merge_frame(k);
    a.update(report, stamp(k), speed(k), p);
  }
  LifelongLayer b(a.tiling());
  a.for_each_tile([&](const LifelongTile& t) {
    LifelongTile& c = b.insert_tile(t.coord);
    c.state = t.state;
    c.accumulator_s = t.accumulator_s;
    c.last_update_us = t.last_update_us;
    c.last_clock_us = t.last_clock_us;
  });
  b.set_clock(a.clock());
  // Continue both on the same map frames (the map itself is shared here; its own persistence is
  // the map tiles' planes).
  for (int k = 30; k < 60; ++k) {
    merge_frame(k);
    a.update(report, stamp(k), speed(k), p);
    b.update(report, stamp(k), speed(k), p);
  }
  ASSERT_EQ(a.tile_coords(), b.tile_coords());
  EXPECT_EQ(a.clock(), b.clock());
  for (const TileCoord c : a.tile_coords()) {
    EXPECT_EQ(a.find_tile(c)->state, b.find_tile(c)->state);
    EXPECT_EQ(a.find_tile(c)->accumulator_s, b.find_tile(c)->accumulator_s);
    EXPECT_EQ(a.find_tile(c)->last_clock_us, b.find_tile(c)->last_clock_us);
  }
}

}  // namespace
}  // namespace evigrid
