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

}  // namespace
}  // namespace evigrid
