// PoseTrack against hand-computed values: at a sample, midway, across the ±π yaw wrap, outside the
// record, inside a gap; the origin rule; the vehicle pose through the INS extrinsics.
#include <algorithm>
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "bench/alloc_counter.hpp"
#include "evigrid/pose_track.hpp"

namespace evigrid {
namespace {

constexpr std::int64_t kT0 = 1'400'000'000'000'000;

InsPose fix(std::int64_t t_us, double n, double e, double down, double roll, double pitch, double yaw) {
  InsPose p;
  p.stamp = from_micros(t_us);
  p.northing_m = n;
  p.easting_m = e;
  p.down_m = down;
  p.roll_rad = roll;
  p.pitch_rad = pitch;
  p.yaw_rad = yaw;
  return p;
}

double heading(const Pose3& p) { return to_pose2(p).yaw_rad; }

TEST(PoseTrack, OriginIsTheFirstFixFlooredToAKilometre) {
  EXPECT_EQ(origin_from_first_fix(5735834.25, 620153.5), (LocalOrigin{5735000.0, 620000.0}));
  PoseTrack track;
  EXPECT_FALSE(track.origin());
  track.add(fix(kT0, 5735834.25, 620153.5, -100.0, 0, 0, 0));
  track.add(fix(kT0 + 20'000, 5736001.0, 619999.0, -100.0, 0, 0, 0));  // crosses both kilometre lines
  EXPECT_EQ(*track.origin(), (LocalOrigin{5735000.0, 620000.0}));
  const PoseLookup p = track.ins_pose(from_micros(kT0 + 20'000));
  ASSERT_TRUE(p.ok());
  EXPECT_DOUBLE_EQ(p.pose.translation().x(), 1001.0);
  EXPECT_DOUBLE_EQ(p.pose.translation().y(), -1.0);
}

TEST(PoseTrack, AFixedOriginIsUsedAndCannotChangeAfterTheFirstFix) {
  PoseTrack track;
  track.set_origin({5734000.0, 621000.0});
  track.add(fix(kT0, 5735834.25, 620153.5, -100.0, 0, 0, 0));
  const PoseLookup p = track.ins_pose(from_micros(kT0));
  ASSERT_TRUE(p.ok());
  EXPECT_DOUBLE_EQ(p.pose.translation().x(), 1834.25);
  EXPECT_DOUBLE_EQ(p.pose.translation().y(), -846.5);
  EXPECT_DOUBLE_EQ(p.pose.translation().z(), -100.0);
  EXPECT_THROW(track.set_origin({0.0, 0.0}), std::logic_error);
}

TEST(PoseTrack, AtASampleReturnsItsPoseWithRzRyRx) {
  PoseTrack track;
  track.add(fix(kT0, 5735500.0, 620500.0, -50.0, 0.1, 0.2, 0.3));
  track.add(fix(kT0 + 20'000, 5735501.0, 620500.0, -50.0, 0.1, 0.2, 0.3));
  const PoseLookup p = track.ins_pose(from_micros(kT0));
  ASSERT_TRUE(p.ok());
  const Eigen::Matrix3d& r = p.pose.linear();
  // R = Rz(0.3)·Ry(0.2)·Rx(0.1), element by element (cos/sin written out).
  const double cr = std::cos(0.1), sr = std::sin(0.1), cp = std::cos(0.2), sp = std::sin(0.2);
  const double cy = std::cos(0.3), sy = std::sin(0.3);
  EXPECT_NEAR(r(0, 0), cy * cp, 1e-12);
  EXPECT_NEAR(r(0, 1), cy * sp * sr - sy * cr, 1e-12);
  EXPECT_NEAR(r(1, 0), sy * cp, 1e-12);
  EXPECT_NEAR(r(2, 0), -sp, 1e-12);
  EXPECT_NEAR(r(2, 1), cp * sr, 1e-12);
  EXPECT_NEAR(r(2, 2), cp * cr, 1e-12);
  EXPECT_DOUBLE_EQ(p.pose.translation().x(), 500.0);
  EXPECT_DOUBLE_EQ(p.pose.translation().y(), 500.0);
}

TEST(PoseTrack, MidwayIsLinearInPositionAndSlerpInRotation) {
  PoseTrack track;
  track.add(fix(kT0, 5735100.0, 620200.0, -10.0, 0.0, 0.0, 0.0));
  track.add(fix(kT0 + 20'000, 5735102.0, 620201.0, -11.0, 0.0, 0.0, 0.2));
  const PoseLookup mid = track.ins_pose(from_micros(kT0 + 10'000));
  ASSERT_TRUE(mid.ok());
  EXPECT_NEAR(mid.pose.translation().x(), 101.0, 1e-9);
  EXPECT_NEAR(mid.pose.translation().y(), 200.5, 1e-9);
  EXPECT_NEAR(mid.pose.translation().z(), -10.5, 1e-9);
  EXPECT_NEAR(heading(mid.pose), 0.1, 1e-12);
  // A quarter of the way (not floored to the earlier sample as the Python SDK does).
  const PoseLookup q = track.ins_pose(from_micros(kT0 + 5'000));
  ASSERT_TRUE(q.ok());
  EXPECT_NEAR(q.pose.translation().x(), 100.5, 1e-9);
  EXPECT_NEAR(heading(q.pose), 0.05, 1e-12);
}

TEST(PoseTrack, InterpolatesAcrossTheYawWrapTheShortWay) {
  PoseTrack track;
  track.add(fix(kT0, 5735000.0, 620000.0, 0.0, 0.0, 0.0, 3.1));
  track.add(fix(kT0 + 20'000, 5735000.0, 620000.0, 0.0, 0.0, 0.0, -3.1));
  const PoseLookup mid = track.ins_pose(from_micros(kT0 + 10'000));
  ASSERT_TRUE(mid.ok());
  // Shortest path: through ±π (facing south), not through 0 (facing north).
  EXPECT_NEAR(std::abs(heading(mid.pose)), std::numbers::pi, 1e-9);
  EXPECT_NEAR(mid.pose.linear()(0, 0), -1.0, 1e-9);
  const PoseLookup quarter = track.ins_pose(from_micros(kT0 + 5'000));
  EXPECT_NEAR(heading(quarter.pose), 3.1 + (2 * std::numbers::pi - 6.2) / 4.0, 1e-9);
}

TEST(PoseTrack, OutsideTheRecordThereIsNoPose) {
  PoseTrack track;
  EXPECT_EQ(track.ins_pose(from_micros(kT0)).status, PoseStatus::kNoData);
  track.add(fix(kT0, 5735000.0, 620000.0, 0.0, 0, 0, 0));
  track.add(fix(kT0 + 20'000, 5735001.0, 620000.0, 0.0, 0, 0, 0));
  EXPECT_EQ(track.ins_pose(from_micros(kT0 - 1)).status, PoseStatus::kBeforeRecord);
  EXPECT_EQ(track.ins_pose(from_micros(kT0 + 20'001)).status, PoseStatus::kAfterRecord);
  EXPECT_TRUE(track.ins_pose(from_micros(kT0 + 20'000)).ok()) << "the last fix itself has a pose";
  EXPECT_STREQ(to_string(PoseStatus::kAfterRecord), "after the last INS fix");
}

TEST(PoseTrack, InsideAGapLongerThanMaxGapThereIsNoPose) {
  PoseTrackParams params;
  params.max_gap = Micros{100'000};
  PoseTrack track(params);
  track.add(fix(kT0, 5735000.0, 620000.0, 0.0, 0, 0, 0));
  track.add(fix(kT0 + 20'000, 5735000.1, 620000.0, 0.0, 0, 0, 0));
  track.add(fix(kT0 + 320'000, 5735003.0, 620000.0, 0.0, 0, 0, 0));  // 300 ms gap
  track.add(fix(kT0 + 340'000, 5735003.1, 620000.0, 0.0, 0, 0, 0));
  EXPECT_EQ(track.ins_pose(from_micros(kT0 + 100'000)).status, PoseStatus::kInGap);
  EXPECT_TRUE(track.ins_pose(from_micros(kT0 + 20'000)).ok()) << "the fixes bounding the gap have poses";
  EXPECT_TRUE(track.ins_pose(from_micros(kT0 + 320'000)).ok());
  EXPECT_TRUE(track.ins_pose(from_micros(kT0 + 330'000)).ok());

  // poses.max_gap changes behaviour: a longer limit bridges the same gap.
  params.max_gap = Micros{500'000};
  PoseTrack lenient(params);
  for (const std::int64_t t : {0, 20'000, 320'000}) lenient.add(fix(kT0 + t, 5735000.0 + t * 1e-5, 620000.0, 0, 0, 0, 0));
  const PoseLookup p = lenient.ins_pose(from_micros(kT0 + 170'000));
  ASSERT_TRUE(p.ok());
  EXPECT_NEAR(p.pose.translation().x(), 1.7, 1e-9);
}

TEST(PoseTrack, VehiclePoseChainsTheInsExtrinsicsInverse) {
  // ins.txt: the INS is 1.7132 m behind, 0.1181 m right of and 1.1948 m below the camera.
  const Pose3 T_vehicle_ins = pose_from_xyzrpy(-1.7132, 0.1181, 1.1948, 0.0, 0.0, 0.0);
  PoseTrack track({}, T_vehicle_ins);
  track.add(fix(kT0, 5735100.0, 620200.0, -10.0, 0.0, 0.0, std::numbers::pi / 2));  // facing east
  const PoseLookup v = track.vehicle_pose(from_micros(kT0));
  ASSERT_TRUE(v.ok());
  // Facing east (vehicle y, right, points south), the camera is 1.7132 m east of the INS, 0.1181 m
  // north (to its left) and 1.1948 m up.
  EXPECT_NEAR(v.pose.translation().x(), 100.0 + 0.1181, 1e-9);
  EXPECT_NEAR(v.pose.translation().y(), 200.0 + 1.7132, 1e-9);
  EXPECT_NEAR(v.pose.translation().z(), -10.0 - 1.1948, 1e-9);
  EXPECT_NEAR(heading(v.pose), std::numbers::pi / 2, 1e-12);
  EXPECT_EQ(track.vehicle_pose(from_micros(kT0 - 1)).status, PoseStatus::kBeforeRecord);
}

TEST(PoseTrack, RefusesOutOfOrderNonFiniteAndOptionallyBadSolutions) {
  PoseTrackParams params;
  params.require_good_solution = true;
  PoseTrack track(params);
  EXPECT_EQ(track.add(fix(kT0, 5735000.0, 620000.0, 0, 0, 0, 0)), PoseTrack::AddResult::kAdded);
  EXPECT_EQ(track.add(fix(kT0, 5735000.0, 620000.0, 0, 0, 0, 0)), PoseTrack::AddResult::kNotIncreasing);
  EXPECT_EQ(track.add(fix(kT0 + 1, std::nan(""), 620000.0, 0, 0, 0, 0)), PoseTrack::AddResult::kNotFinite);
  InsPose bad = fix(kT0 + 2, 5735000.0, 620000.0, 0, 0, 0, 0);
  bad.solution_good = false;
  EXPECT_EQ(track.add(bad), PoseTrack::AddResult::kBadSolution);
  EXPECT_EQ(PoseTrack().add(bad), PoseTrack::AddResult::kAdded) << "accepted unless required";
  EXPECT_EQ(track.size(), 1U);
}

TEST(PoseTrack, ForgetBeforeKeepsWhatLaterQueriesNeed) {
  PoseTrack track;
  for (int k = 0; k < 10; ++k) track.add(fix(kT0 + 20'000 * k, 5735000.0 + k, 620000.0, 0, 0, 0, 0));
  track.forget_before(from_micros(kT0 + 50'000));
  EXPECT_EQ(track.size(), 8U);  // keeps the fix at 40 ms
  const PoseLookup p = track.ins_pose(from_micros(kT0 + 50'000));
  ASSERT_TRUE(p.ok());
  EXPECT_NEAR(p.pose.translation().x(), 2.5, 1e-9);
}

TEST(PoseTrack, StreamingWithForgetBeforeStaysExactAndStopsAllocating) {
  // Ten minutes of 50 Hz fixes and odometry, a query at every midpoint, the history trimmed to the
  // last 0.5 s as a pipeline does: the FIFOs compact in place many times over, every answer stays
  // the hand-computed one, and after the first fix no fix or odometry sample allocates.
  PoseTrack track;
  const auto odo_sample = [](std::int64_t t_us) {
    Odometry o;
    o.stamp = from_micros(t_us);
    o.speed_mps = 5.0;
    return o;
  };
  track.add(fix(kT0, 5735000.0, 620000.0, 0, 0, 0, 0));
  track.add(odo_sample(kT0));
  const long long before = bench::allocations();
  std::size_t max_size = 0;
  for (std::int64_t k = 1; k < 30'000; ++k) {
    const std::int64_t t = kT0 + 20'000 * k;
    ASSERT_EQ(track.add(fix(t, 5735000.0 + 0.1 * static_cast<double>(k), 620000.0, 0, 0, 0, 0)),
              PoseTrack::AddResult::kAdded);
    ASSERT_EQ(track.add(odo_sample(t)), PoseTrack::AddResult::kAdded);
    const PoseLookup p = track.ins_pose(from_micros(t - 10'000));
    ASSERT_TRUE(p.ok()) << "k " << k << ": " << to_string(p.status);
    ASSERT_NEAR(p.pose.translation().x(), 0.1 * (static_cast<double>(k) - 0.5), 1e-9) << "k " << k;
    ASSERT_DOUBLE_EQ(*track.odometry_speed(from_micros(t - 10'000)), 5.0);
    track.forget_before(from_micros(t - 500'000));
    max_size = std::max(max_size, track.size());
  }
  EXPECT_EQ(bench::allocations() - before, 0);
  EXPECT_EQ(max_size, 26U) << "the fixes of the last 0.5 s plus the one before";
  EXPECT_EQ(track.first_stamp(), from_micros(kT0 + 20'000 * (30'000 - 26)));
  EXPECT_EQ(track.ins_pose(from_micros(kT0)).status, PoseStatus::kBeforeRecord) << "forgotten";
}

Odometry odo(std::int64_t t_us, double speed, double yaw_rate) {
  Odometry o;
  o.stamp = from_micros(t_us);
  o.speed_mps = speed;
  o.yaw_rate_radps = yaw_rate;
  return o;
}

/// Fixes at 0 and 20 ms, a 480 ms gap, fixes at 500 and 520 ms; heading north (yaw 0).
PoseTrack gap_track(const PoseTrackParams& params) {
  PoseTrack track(params);
  for (const std::int64_t t : {0, 20'000, 500'000, 520'000}) {
    track.add(fix(kT0 + t, 5735000.0 + 10.0 * 1e-6 * static_cast<double>(t), 620000.0, 0, 0, 0, 0));
  }
  return track;
}

TEST(PoseTrack, DeadReckonsAcrossAGapWhenOdometryCoversIt) {
  PoseTrack track = gap_track({});
  for (int k = 0; k <= 26; ++k) track.add(odo(kT0 + 20'000LL * k, 10.0, 0.0));  // 50 Hz, 10 m/s
  const PoseLookup p = track.ins_pose(from_micros(kT0 + 170'000));
  ASSERT_TRUE(p.ok()) << to_string(p.status);
  EXPECT_TRUE(p.dead_reckoned);
  EXPECT_NEAR(p.pose.translation().x(), 0.2 + 10.0 * 0.15, 1e-9);  // from the fix at 20 ms
  EXPECT_NEAR(p.pose.translation().y(), 0.0, 1e-9);
  EXPECT_FALSE(track.ins_pose(from_micros(kT0 + 10'000)).dead_reckoned) << "interpolated between fixes";
}

TEST(PoseTrack, DeadReckoningTurnsWithTheYawRateLeftPositive) {
  PoseTrack track = gap_track({});
  for (int k = 0; k <= 26; ++k) track.add(odo(kT0 + 20'000LL * k, 5.0, 0.2));  // turning left
  const PoseLookup p = track.ins_pose(from_micros(kT0 + 220'000));
  ASSERT_TRUE(p.ok());
  // 0.2 s at 0.2 rad/s to the left: NED yaw 0 -> -0.04; the arc bends west (negative easting).
  EXPECT_NEAR(heading(p.pose), -0.04, 1e-12);
  EXPECT_NEAR(p.pose.translation().x(), 0.2 + 5.0 * 0.2, 1e-3);
  EXPECT_LT(p.pose.translation().y(), 0.0);
  EXPECT_NEAR(p.pose.translation().y(), -5.0 * 0.2 * 0.02, 1e-4);  // ~ v·dt·sin(mean heading)

  PoseTrackParams right;
  right.yaw_rate_left_positive = false;
  PoseTrack track_r = gap_track(right);
  for (int k = 0; k <= 26; ++k) track_r.add(odo(kT0 + 20'000LL * k, 5.0, 0.2));
  EXPECT_NEAR(heading(track_r.ins_pose(from_micros(kT0 + 220'000)).pose), 0.04, 1e-12);
}

TEST(PoseTrack, NoDeadReckoningWithoutOdometryCoverageOrWhenDisabled) {
  PoseTrack sparse = gap_track({});
  for (int k = 0; k <= 5; ++k) sparse.add(odo(kT0 + 20'000LL * k, 10.0, 0.0));  // stops at 100 ms
  EXPECT_TRUE(sparse.ins_pose(from_micros(kT0 + 100'000)).ok()) << "at the last sample";
  EXPECT_NEAR(sparse.ins_pose(from_micros(kT0 + 100'000)).pose.translation().x(), 0.2 + 10.0 * 0.08, 1e-9);
  EXPECT_EQ(sparse.ins_pose(from_micros(kT0 + 100'001)).status, PoseStatus::kInGap)
      << "never extrapolated past the last odometry sample";
  EXPECT_EQ(sparse.ins_pose(from_micros(kT0 + 150'000)).status, PoseStatus::kInGap);
  EXPECT_EQ(sparse.ins_pose(from_micros(kT0 + 300'000)).status, PoseStatus::kInGap);

  PoseTrackParams off;
  off.dead_reckoning = false;
  PoseTrack disabled = gap_track(off);
  for (int k = 0; k <= 26; ++k) disabled.add(odo(kT0 + 20'000LL * k, 10.0, 0.0));
  EXPECT_EQ(disabled.ins_pose(from_micros(kT0 + 170'000)).status, PoseStatus::kInGap);
}

TEST(PoseTrack, DeadReckoningAtVoRateHoldsEachSampleUntilTheNext) {
  // VO-like odometry at 16 Hz (62.5 ms, closer than max_gap = 100 ms): 8 m/s from the sample at
  // 0 ms, 4 m/s from 62.5 ms on, 6 m/s from 125 ms on. Stamps after the fix at 20 ms.
  PoseTrack track = gap_track({});
  track.add(odo(kT0, 8.0, 0.0));
  track.add(odo(kT0 + 62'500, 4.0, 0.0));
  track.add(odo(kT0 + 125'000, 6.0, 0.0));
  track.add(odo(kT0 + 187'500, 6.0, 0.0));
  // t = 150 ms: 0.2 m (fix) + 8·0.0425 + 4·0.0625 + 6·0.025 = 0.2 + 0.34 + 0.25 + 0.15.
  const PoseLookup p = track.ins_pose(from_micros(kT0 + 150'000));
  ASSERT_TRUE(p.ok()) << to_string(p.status);
  EXPECT_TRUE(p.dead_reckoned);
  EXPECT_NEAR(p.pose.translation().x(), 0.94, 1e-9);
  // Covered up to the last sample (187.5 ms) and no further.
  ASSERT_TRUE(track.ins_pose(from_micros(kT0 + 187'500)).ok());
  EXPECT_NEAR(track.ins_pose(from_micros(kT0 + 187'500)).pose.translation().x(), 0.94 + 6.0 * 0.0375, 1e-9);
  EXPECT_EQ(track.ins_pose(from_micros(kT0 + 200'000)).status, PoseStatus::kInGap);
}

TEST(PoseTrack, AnInsOutageIsBridgedOnceTheOdometryOutlivesTheGapLimit) {
  // Fixes at 0 and 20 ms only (10 m/s north), then the INS is silent; odometry goes on at 50 Hz.
  PoseTrack track;
  track.add(fix(kT0, 5735000.0, 620000.0, 0, 0, 0, 0));
  track.add(fix(kT0 + 20'000, 5735000.2, 620000.0, 0, 0, 0, 0));
  for (int k = 0; k <= 5; ++k) track.add(odo(kT0 + 20'000LL * k, 10.0, 0.0));  // up to 100 ms
  // Odometry only 80 ms past the last fix: a fix may still come within max_gap, so not yet known.
  EXPECT_EQ(track.ins_pose(from_micros(kT0 + 60'000)).status, PoseStatus::kAfterRecord);
  track.add(odo(kT0 + 120'000, 10.0, 0.0));
  track.add(odo(kT0 + 140'000, 5.0, 0.0));  // 120 ms past the last fix: the INS is out
  const PoseLookup p = track.ins_pose(from_micros(kT0 + 60'000));
  ASSERT_TRUE(p.ok()) << to_string(p.status);
  EXPECT_TRUE(p.dead_reckoned);
  EXPECT_NEAR(p.pose.translation().x(), 0.2 + 10.0 * 0.04, 1e-9);
  EXPECT_NEAR(track.ins_pose(from_micros(kT0 + 140'000)).pose.translation().x(), 0.2 + 10.0 * 0.12, 1e-9);
  EXPECT_EQ(track.ins_pose(from_micros(kT0 + 140'001)).status, PoseStatus::kAfterRecord)
      << "not past the newest odometry sample";
  // The same pose once the INS is back (the gap then lies between two fixes).
  track.add(fix(kT0 + 400'000, 5735004.0, 620000.0, 0, 0, 0, 0));
  EXPECT_EQ(track.ins_pose(from_micros(kT0 + 60'000)).pose.translation(), p.pose.translation());

  PoseTrackParams off;
  off.dead_reckoning = false;
  PoseTrack disabled(off);
  disabled.add(fix(kT0, 5735000.0, 620000.0, 0, 0, 0, 0));
  for (int k = 0; k <= 10; ++k) disabled.add(odo(kT0 + 20'000LL * k, 10.0, 0.0));
  EXPECT_EQ(disabled.ins_pose(from_micros(kT0 + 60'000)).status, PoseStatus::kAfterRecord);
}

TEST(PoseTrack, OdometrySpeedIsTheLatestSampleAtOrBeforeTheTime) {
  PoseTrack track = gap_track({});
  EXPECT_FALSE(track.odometry_speed(from_micros(kT0 + 10'000))) << "no odometry";
  track.add(odo(kT0 + 10'000, 3.5, 0.0));
  track.add(odo(kT0 + 72'500, -1.25, 0.1));
  EXPECT_FALSE(track.odometry_speed(from_micros(kT0 + 9'999))) << "before the first sample";
  EXPECT_DOUBLE_EQ(*track.odometry_speed(from_micros(kT0 + 10'000)), 3.5);
  EXPECT_DOUBLE_EQ(*track.odometry_speed(from_micros(kT0 + 72'499)), 3.5);
  EXPECT_DOUBLE_EQ(*track.odometry_speed(from_micros(kT0 + 72'500)), -1.25);
  EXPECT_DOUBLE_EQ(*track.odometry_speed(from_micros(kT0 + 172'500)), -1.25) << "max_gap old";
  EXPECT_FALSE(track.odometry_speed(from_micros(kT0 + 172'501))) << "stale: older than max_gap";
}

}  // namespace
}  // namespace evigrid
