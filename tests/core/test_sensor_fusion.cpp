// Local sensor fusion: the stereo discount by distance (law in sensor_fusion.hpp) and FG = LG ⊕ SG'.
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "evigrid/bba.hpp"
#include "evigrid/sensor_fusion.hpp"

namespace evigrid {
namespace {

TEST(StereoDiscount, AlphaIsOneUpToTheFullConfidenceRangeThenFallsAsOneOverDistance) {
  FusionParams p;
  p.full_confidence_range_m = 10.0;
  EXPECT_EQ(stereo_discount_alpha(0.0, p), 1.0F);
  EXPECT_EQ(stereo_discount_alpha(5.0, p), 1.0F);
  EXPECT_EQ(stereo_discount_alpha(10.0, p), 1.0F);
  EXPECT_FLOAT_EQ(stereo_discount_alpha(20.0, p), 0.5F);
  EXPECT_FLOAT_EQ(stereo_discount_alpha(40.0, p), 0.25F);
  p.full_confidence_range_m = 20.0;  // the knob moves the law
  EXPECT_FLOAT_EQ(stereo_discount_alpha(40.0, p), 0.5F);
}

TEST(StereoDiscount, ClampsStayInsideTheirBounds) {
  FusionParams p;
  p.min_alpha = 0.2;
  p.max_alpha = 0.8;
  EXPECT_FLOAT_EQ(stereo_discount_alpha(1.0, p), 0.8F);
  EXPECT_FLOAT_EQ(stereo_discount_alpha(1000.0, p), 0.2F);
  EXPECT_FLOAT_EQ(stereo_discount_alpha(25.0, p), 0.4F);
}

TEST(StereoDiscount, DiscountsEachCellByItsDistanceToTheCamera) {
  // 1 m cells, x ∈ [0, 40), one row; camera at (0.5, 0.5): cell ix at distance ix.
  EvidenceGrid sg(GridGeometry{1.0, 0.0, 0.0, 40, 1, Frame::kVehicle});
  const Bba obstacle{0.0F, 0.0F, 0.6F, 0.4F};
  for (std::size_t i = 0; i < sg.cells(); ++i) sg.set(i, obstacle);
  FusionParams p;
  EvidenceGrid out;
  std::vector<float> alpha(sg.cells());
  discount_stereo_by_distance(sg, 0.5, 0.5, p, out, alpha);
  EXPECT_EQ(out.at(std::size_t{5}), discount(obstacle, 1.0F));  // α = 1: unchanged up to rounding of m(Ω)
  EXPECT_FLOAT_EQ(out.at(std::size_t{20}).occ, 0.3F);
  EXPECT_FLOAT_EQ(out.at(std::size_t{20}).omega, 0.7F);
  EXPECT_FLOAT_EQ(out.at(std::size_t{30}).occ, 0.2F);
  EXPECT_FLOAT_EQ(alpha[30], 1.0F / 3.0F);
  // Without table space the result is the same.
  EvidenceGrid out2;
  discount_stereo_by_distance(sg, 0.5, 0.5, p, out2, {});
  for (std::size_t i = 0; i < sg.cells(); ++i) ASSERT_EQ(out.at(i), out2.at(i));
  // The in-place form with a precomputed table.
  stereo_discount_table(sg.geometry(), 0.5, 0.5, p, alpha);
  discount_stereo_by_distance(sg, alpha);
  for (std::size_t i = 0; i < sg.cells(); ++i) ASSERT_EQ(sg.at(i), out.at(i));
}

TEST(SensorFusion, FusedGridIsDempsterOfLaserAndDiscountedStereo) {
  const GridGeometry g{1.0, 0.0, 0.0, 4, 1, Frame::kVehicle};
  EvidenceGrid lg(g);
  EvidenceGrid sg(g);
  const Bba laser_free{0.0F, 0.7F, 0.0F, 0.3F};
  const Bba laser_occ{0.0F, 0.0F, 0.7F, 0.3F};
  const Bba stereo_occ{0.0F, 0.0F, 0.5F, 0.5F};
  lg.set(std::size_t{0}, laser_occ);   // both see the obstacle
  sg.set(std::size_t{0}, stereo_occ);
  sg.set(std::size_t{1}, stereo_occ);  // only the camera sees it (above the laser plane)
  lg.set(std::size_t{2}, laser_free);  // the laser says free, the camera says occupied
  sg.set(std::size_t{2}, stereo_occ);
  EvidenceGrid fg;
  std::vector<float> conflict(g.cells());
  fuse_laser_stereo(lg, sg, fg, conflict);
  EXPECT_EQ(fg.at(std::size_t{0}), dempster(laser_occ, stereo_occ).m);
  EXPECT_FLOAT_EQ(fg.at(std::size_t{0}).occ, 0.85F);
  EXPECT_EQ(fg.at(std::size_t{1}), stereo_occ);
  EXPECT_FLOAT_EQ(conflict[2], 0.35F);
  EXPECT_FLOAT_EQ(fg.at(std::size_t{2}).free, 0.35F / 0.65F);
  EXPECT_EQ(fg.at(std::size_t{3}), kVacuous);
  EXPECT_EQ(conflict[3], 0.0F);
}

// --- laser free evidence vouches only for the scan planes -----------------------------------

TEST(HiddenRule, FreeMassIsDiscountedByTheHiddenBelief) {
  const Bba laser_free{0.0F, 0.8F, 0.0F, 0.2F};
  EXPECT_EQ(discount_free_by_hidden(laser_free, 0.0F), laser_free);
  const Bba half = discount_free_by_hidden(laser_free, 0.5F);
  EXPECT_FLOAT_EQ(half.free, 0.4F);
  EXPECT_FLOAT_EQ(half.omega, 0.6F);
  EXPECT_EQ(half.occ, 0.0F);
  const Bba all = discount_free_by_hidden(laser_free, 1.0F);
  EXPECT_EQ(all.free, 0.0F);
  EXPECT_FLOAT_EQ(all.omega, 1.0F);
  // Occupied and conflict mass are untouched; out-of-range beliefs clamp.
  const Bba mixed{0.1F, 0.5F, 0.2F, 0.2F};
  const Bba m = discount_free_by_hidden(mixed, 2.0F);
  EXPECT_EQ(m.empty, 0.1F);
  EXPECT_EQ(m.occ, 0.2F);
  EXPECT_EQ(m.free, 0.0F);
  EXPECT_FLOAT_EQ(m.omega, 0.7F);
  EXPECT_EQ(discount_free_by_hidden(mixed, -1.0F), mixed);  // kOutOfStereoView: no belief
}

TEST(HiddenRule, DoorCellSeenByStereoOnlyIsOccupiedAfterFusion) {
  // Three cells: a door above the laser planes (stereo O, hidden), an obstacle the laser also
  // sees in band (stereo O, not hidden), and a stereo false positive on a free road (not hidden).
  EvidenceGrid lg(GridGeometry{1.0, 0.0, 0.0, 3, 1, Frame::kVehicle});
  EvidenceGrid sg(lg.geometry());
  const Bba laser_free{0.0F, 0.8F, 0.0F, 0.2F};
  const Bba stereo_occ{0.0F, 0.0F, 0.6F, 0.4F};
  for (std::size_t i = 0; i < 3; ++i) {
    lg.set(i, laser_free);
    sg.set(i, stereo_occ);
  }
  const std::vector<float> hidden{0.6F, 0.0F, kOutOfStereoView};
  EvidenceGrid fg;
  std::vector<float> conflict(3, -1.0F);
  fuse_laser_stereo(lg, sg, hidden, fg, conflict);
  // Door: LG' = {F 0.32, Ω 0.68}; ∩ SG' = F 0.128, O 0.408, Ω 0.272, K 0.192; normalised.
  EXPECT_NEAR(fg.at(0).occ, 0.408F / 0.808F, 1e-6F);
  EXPECT_NEAR(fg.at(0).free, 0.128F / 0.808F, 1e-6F);
  EXPECT_NEAR(conflict[0], 0.192F, 1e-6F);
  EXPECT_GT(fg.at(0).occ, fg.at(0).free);
  // The others: plain Dempster, F 0.32 / O 0.12 / K 0.48, free wins.
  for (std::size_t i = 1; i < 3; ++i) {
    EXPECT_NEAR(fg.at(i).free, 0.32F / 0.52F, 1e-6F) << i;
    EXPECT_NEAR(fg.at(i).occ, 0.12F / 0.52F, 1e-6F) << i;
    EXPECT_NEAR(conflict[i], 0.48F, 1e-6F) << i;
  }
}

}  // namespace
}  // namespace evigrid
