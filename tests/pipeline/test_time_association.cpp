// Time association: a pose at each frame's own stamp, pairing only with frames already arrived
// (mutual nearest, within a tolerance; nothing waits for a partner still to come), bounded holding
// (live drops the oldest, counted).
#include "pipeline/time_association.hpp"

#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "support.hpp"

namespace evigrid::pipeline {
namespace {

using test::LinearPoses;

InsPose fix(std::int64_t t_ms, double x) {
  InsPose p;
  p.stamp = from_micros(t_ms * 1000);
  p.northing_m = x;
  return p;
}
PendingFrame frame(SlotIndex slot, std::int64_t t_ms, std::uint64_t ticket) {
  return PendingFrame{slot, from_micros(t_ms * 1000), ticket};
}

struct Given {
  Stream stream;
  SlotIndex slot;
  GiveBack why;
};

class TimeAssociationTest : public ::testing::Test {
 protected:
  explicit TimeAssociationTest(Mode mode = Mode::kReplay, std::size_t limit = 4) {
    AssociationParams p;
    p.pair_tolerance = Micros{25'000};
    p.laser_limit = limit;
    p.stereo_limit = limit;
    p.mode = mode;
    assoc = std::make_unique<TimeAssociation>(p, poses, [this](Stream s, SlotIndex i, GiveBack w) {
      given.push_back({s, i, w});
    });
  }
  void ins(std::int64_t t_ms, double x) { poses.add(fix(t_ms, x)); }
  /// Every association decided now, as "L<t_L>+S<t_S>", "L<t_L>" or "S<t_S>" [ms].
  std::vector<std::string> decide() {
    std::vector<std::string> out;
    while (auto a = assoc->next()) {
      std::string u;
      if (a->laser) u += "L" + std::to_string(to_micros(a->laser->stamp) / 1000);
      if (a->laser && a->stereo) u += "+";
      if (a->stereo) u += "S" + std::to_string(to_micros(a->stereo->stamp) / 1000);
      out.push_back(u);
    }
    return out;
  }
  LinearPoses poses;
  std::unique_ptr<TimeAssociation> assoc;
  std::vector<Given> given;
  std::uint64_t ticket = 0;
};

TEST_F(TimeAssociationTest, EachFrameGetsThePoseAtItsOwnStamp) {
  ins(0, 0.0);
  assoc->add(Stream::kLaser, frame(1, 10, ticket++));
  assoc->add(Stream::kStereo, frame(2, 30, ticket++));
  EXPECT_FALSE(assoc->next()) << "no fix after the frames yet: the pose is pending";
  ins(100, 10.0);
  const auto a = assoc->next();
  ASSERT_TRUE(a);
  ASSERT_TRUE(a->laser && a->stereo);
  EXPECT_NEAR(a->laser_pose.translation().x(), 1.0, 1e-12);   // 10 ms of 100 ms
  EXPECT_NEAR(a->stereo_pose.translation().x(), 3.0, 1e-12);  // its own time, not the laser's
  EXPECT_EQ(a->reference_stamp(), from_micros(30'000));        // pairs are fused at t_S
}

TEST_F(TimeAssociationTest, FramesFartherApartThanTheToleranceGoAlone) {
  ins(0, 0.0);
  assoc->add(Stream::kLaser, frame(1, 10, ticket++));
  assoc->add(Stream::kStereo, frame(2, 40, ticket++));  // 30 ms > 25 ms
  ins(100, 1.0);
  auto a = assoc->next();
  ASSERT_TRUE(a);
  EXPECT_TRUE(a->laser && !a->stereo);
  a = assoc->next();
  ASSERT_TRUE(a) << "the stereo pair's pose is known: it goes alone at once";
  EXPECT_TRUE(!a->laser && a->stereo);
  EXPECT_FALSE(assoc->next());
}

TEST_F(TimeAssociationTest, PairsOnlyMutuallyNearestFrames) {
  ins(0, 0.0);
  // L1 at 0, S at 20, L2 at 30: S is within the tolerance of both; L2 is nearer.
  assoc->add(Stream::kLaser, frame(1, 0, ticket++));
  assoc->add(Stream::kStereo, frame(2, 20, ticket++));
  assoc->add(Stream::kLaser, frame(3, 30, ticket++));
  ins(200, 1.0);
  auto a = assoc->next();
  ASSERT_TRUE(a);
  EXPECT_TRUE(a->laser && !a->stereo);
  EXPECT_EQ(a->laser->slot, 1U);
  a = assoc->next();
  ASSERT_TRUE(a && a->laser && a->stereo);
  EXPECT_EQ(a->laser->slot, 3U);
  EXPECT_EQ(a->stereo->slot, 2U);
}

TEST_F(TimeAssociationTest, PairsWithAPartnerThatArrivedBeforeItsPoseWasKnown) {
  ins(0, 0.0);
  assoc->add(Stream::kLaser, frame(1, 3, ticket++));
  EXPECT_TRUE(decide().empty()) << "the laser's pose waits for the fix after 3 ms";
  assoc->add(Stream::kStereo, frame(2, 15, ticket++));
  EXPECT_TRUE(decide().empty());
  ins(20, 1.0);
  EXPECT_EQ(decide(), (std::vector<std::string>{"L3+S15"}));
}

TEST_F(TimeAssociationTest, NeverWaitsForAPartnerStillToCome) {
  ins(0, 0.0);
  assoc->add(Stream::kLaser, frame(1, 3, ticket++));
  ins(20, 1.0);
  EXPECT_EQ(decide(), (std::vector<std::string>{"L3"}))
      << "decided at the fix: a stereo pair within the tolerance may still come, it is not waited for";
  assoc->add(Stream::kStereo, frame(2, 21, ticket++));  // 18 ms after the laser: too late to pair
  EXPECT_TRUE(decide().empty());
  ins(40, 2.0);
  EXPECT_EQ(decide(), (std::vector<std::string>{"S21"}));
}

TEST_F(TimeAssociationTest, SimulatedRatesAreDecidedAtTheFixAfterEachFrame) {
  // The simulator's clocks: INS every 20 ms, stereo at 1 + 62.5·k ms, LD-MRS at 3 + 80·k ms,
  // published in time order. Each frame is decided at the first fix at or after its stamp, paired
  // only with a frame of the other stream that arrived before that fix.
  std::vector<std::vector<std::string>> after_fix;
  auto fix_at = [&](std::int64_t t) {
    ins(t, static_cast<double>(t));
    after_fix.push_back(decide());
  };
  auto laser = [&](std::int64_t t) {
    assoc->add(Stream::kLaser, frame(static_cast<SlotIndex>(t), t, ticket++));
    EXPECT_TRUE(decide().empty()) << "laser at " << t << " ms: its pose is not known yet";
  };
  auto stereo = [&](std::int64_t t) {
    assoc->add(Stream::kStereo, frame(static_cast<SlotIndex>(t), t, ticket++));
    EXPECT_TRUE(decide().empty()) << "stereo at " << t << " ms: its pose is not known yet";
  };
  fix_at(0);
  stereo(1);
  laser(3);
  fix_at(20);
  fix_at(40);
  fix_at(60);
  stereo(63);
  fix_at(80);
  laser(83);
  fix_at(100);
  fix_at(120);
  stereo(126);
  fix_at(140);
  fix_at(160);
  laser(163);
  fix_at(180);
  stereo(188);
  fix_at(200);
  using V = std::vector<std::string>;
  const std::vector<V> expected{V{}, V{"L3+S1"}, V{}, V{}, V{"S63"}, V{"L83"}, V{}, V{"S126"}, V{}, V{"L163"},
                                V{"S188"}};
  EXPECT_EQ(after_fix, expected) << "S63 and L83 are 20 ms apart, but L83 arrives after S63 was decided";
}

TEST(LiveTimeAssociation, APartnerWhosePoseIsPendingIsNotWaitedFor) {
  // Live frames may arrive out of stamp order: the stereo pair at 30 ms is held (no fix after it
  // yet) when the laser scan at 12 ms arrives with its pose known: the scan goes alone.
  LinearPoses poses;
  AssociationParams p;
  p.mode = Mode::kLive;
  TimeAssociation assoc(p, poses, [](Stream, SlotIndex, GiveBack) {});
  poses.add(fix(0, 0.0));
  poses.add(fix(20, 1.0));
  assoc.add(Stream::kStereo, frame(1, 30, 0));
  EXPECT_FALSE(assoc.next());
  assoc.add(Stream::kLaser, frame(2, 12, 1));
  auto a = assoc.next();
  ASSERT_TRUE(a);
  EXPECT_TRUE(a->laser && !a->stereo);
  EXPECT_FALSE(assoc.next());
  poses.add(fix(40, 2.0));
  a = assoc.next();
  ASSERT_TRUE(a);
  EXPECT_TRUE(!a->laser && a->stereo);
}

TEST_F(TimeAssociationTest, FrameWithoutPoseIsSkippedAndGivenBack) {
  ins(100, 0.0);
  assoc->add(Stream::kLaser, frame(7, 50, ticket++));  // before the first fix: never a pose
  ins(200, 1.0);
  EXPECT_FALSE(assoc->next());
  ASSERT_EQ(given.size(), 1U);
  EXPECT_EQ(given[0].slot, 7U);
  EXPECT_EQ(given[0].why, GiveBack::kSkipped);
}

TEST_F(TimeAssociationTest, FinishDecidesEverythingHeld) {
  ins(0, 0.0);
  ins(100, 1.0);
  assoc->add(Stream::kLaser, frame(1, 10, ticket++));
  assoc->add(Stream::kStereo, frame(2, 500, ticket++));  // after the last fix
  assoc->finish();
  auto a = assoc->next();
  ASSERT_TRUE(a && a->laser);
  EXPECT_FALSE(assoc->next());
  ASSERT_EQ(given.size(), 1U);
  EXPECT_EQ(given[0].stream, Stream::kStereo);
}

class LiveAssociationTest : public TimeAssociationTest {
 protected:
  LiveAssociationTest() : TimeAssociationTest(Mode::kLive, 2) {}
};

TEST_F(LiveAssociationTest, BeyondTheLimitTheOldestIsDroppedAndCounted) {
  for (SlotIndex i = 0; i < 5; ++i) assoc->add(Stream::kLaser, frame(i, 10 * i, ticket++));
  ASSERT_EQ(given.size(), 3U);
  for (SlotIndex i = 0; i < 3; ++i) {
    EXPECT_EQ(given[i].slot, i) << "oldest first";
    EXPECT_EQ(given[i].why, GiveBack::kDropped);
  }
  EXPECT_EQ(assoc->held(Stream::kLaser), 2U);
}

}  // namespace
}  // namespace evigrid::pipeline

// Dead reckoning (live runs without an INS) lives beside the association it feeds.
#include "pipeline/dead_reckoning.hpp"

namespace evigrid::pipeline {
namespace {

Odometry odo(std::int64_t t_ms, double v, double w) {
  Odometry o;
  o.stamp = from_micros(t_ms * 1000);
  o.speed_mps = v;
  o.yaw_rate_radps = w;
  return o;
}

TEST(DeadReckoningPoses, IntegratesSpeedAndYawRateBetweenMessages) {
  DeadReckoningPoses p(false);
  EXPECT_EQ(p.query(from_micros(0)).status, PoseSource::Status::kPending);
  p.add(odo(0, 2.0, 0.0));
  p.add(odo(1000, 2.0, 0.5));
  p.add(odo(2000, 0.0, 0.0));
  const auto a = p.query(from_micros(500'000));
  ASSERT_EQ(a.status, PoseSource::Status::kReady);
  EXPECT_NEAR(a.pose.translation().x(), 1.0, 1e-12);  // 2 m/s for 0.5 s, straight
  const auto b = p.query(from_micros(2'000'000));
  ASSERT_EQ(b.status, PoseSource::Status::kReady);
  // Second second: heading 0 -> 0.5 rad, midpoint 0.25 rad, 2 m travelled.
  EXPECT_NEAR(b.pose.translation().x(), 2.0 + 2.0 * std::cos(0.25), 1e-9);
  EXPECT_NEAR(b.pose.translation().y(), 2.0 * std::sin(0.25), 1e-9);
  EXPECT_NEAR(to_pose2(b.pose).yaw_rad, 0.5, 1e-12);
  EXPECT_EQ(p.query(from_micros(2'500'000)).status, PoseSource::Status::kPending);
  p.finish();
  EXPECT_EQ(p.query(from_micros(2'500'000)).status, PoseSource::Status::kNone);
}

TEST(DeadReckoningPoses, StationaryRigIsAlwaysAtTheOrigin) {
  DeadReckoningPoses p(true);
  const auto a = p.query(from_micros(123));
  ASSERT_EQ(a.status, PoseSource::Status::kReady);
  EXPECT_TRUE(a.pose.isApprox(Pose3::Identity()));
}

}  // namespace
}  // namespace evigrid::pipeline
