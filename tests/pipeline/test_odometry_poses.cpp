// Odometry in the pipeline (CAN or vo/vo.csv): it bridges INS gaps by dead reckoning from the last
// fix (PoseTrack's rule, pipeline/core_stages.hpp's PoseTrackSource) and gives the life-long
// layer's speed (PoseSource::speed_mps at the unit's time, FrameUnit::odometry_speed_mps). Unit
// tests with literal values, then whole replays of a small log with an INS gap and vo.csv.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <unistd.h>
#include <tbb/global_control.h>

#include "pipeline/core_stages.hpp"
#include "small_log.hpp"
#include "tools/run/replay_mapping.hpp"
#include "tests/support/files.hpp"

namespace evigrid::cli {
namespace {

using namespace test;
using ::evigrid::test::file_bytes;

InsPose fix_at(std::int64_t t_us, double north_m) {
  InsPose p;
  p.stamp = from_micros(kT0 + t_us);
  p.northing_m = kN0 + north_m;
  p.easting_m = kE0;
  return p;
}

Odometry odo_at(std::int64_t t_us, double speed, double yaw_rate) {
  Odometry o;
  o.stamp = from_micros(kT0 + t_us);
  o.speed_mps = speed;
  o.yaw_rate_radps = yaw_rate;
  return o;
}

TEST(OdometryPoses, PoseTrackSourceBridgesAnInsGapWithOdometry) {
  PoseTrack track;  // max_gap 100 ms, dead reckoning on; identity extrinsics
  pipeline::PoseTrackSource poses(track);
  poses.add(fix_at(0, 0.0));
  poses.add(fix_at(20'000, 0.1));   // 5 m/s north
  poses.add(fix_at(520'000, 2.6));  // after a 500 ms gap
  // 25 Hz odometry: 5 m/s, then 2 m/s from 200 ms on, until 300 ms.
  for (std::int64_t t = 0; t <= 300'000; t += 40'000) poses.add(odo_at(t, t < 200'000 ? 5.0 : 2.0, 0.0));
  poses.add(odo_at(300'000, 2.0, 0.0));
  const double x0 = std::floor(kN0 / 1000.0) * 1000.0;  // the local origin's northing

  // 250 ms: fix at 20 ms (0.1 m) + 5 m/s · 0.18 s (to the sample at 200 ms) + 2 m/s · 0.05 s.
  const auto in_gap = poses.query(from_micros(kT0 + 250'000));
  ASSERT_EQ(in_gap.status, pipeline::PoseSource::Status::kReady);
  EXPECT_NEAR(in_gap.pose.translation().x(), kN0 - x0 + 0.1 + 0.9 + 0.1, 1e-9);
  // 300 ms is the last odometry sample: covered; past it there is no pose (never extrapolated).
  EXPECT_EQ(poses.query(from_micros(kT0 + 300'000)).status, pipeline::PoseSource::Status::kReady);
  EXPECT_EQ(poses.query(from_micros(kT0 + 300'001)).status, pipeline::PoseSource::Status::kNone);
  // Speeds: the latest sample at or before the time.
  EXPECT_DOUBLE_EQ(*poses.speed_mps(from_micros(kT0 + 199'999)), 5.0);
  EXPECT_DOUBLE_EQ(*poses.speed_mps(from_micros(kT0 + 250'000)), 2.0);
  EXPECT_FALSE(poses.speed_mps(from_micros(kT0 + 400'001))) << "older than max_gap";
  poses.add(odo_at(300'000, 9.0, 0.0));  // not increasing
  EXPECT_EQ(poses.odometry_refused(), 1U);

  // Without odometry the gap has no pose.
  PoseTrack bare;
  pipeline::PoseTrackSource no_odo(bare);
  no_odo.add(fix_at(0, 0.0));
  no_odo.add(fix_at(20'000, 0.1));
  no_odo.add(fix_at(520'000, 2.6));
  EXPECT_EQ(no_odo.query(from_micros(kT0 + 250'000)).status, pipeline::PoseSource::Status::kNone);
  EXPECT_FALSE(no_odo.speed_mps(from_micros(kT0 + 250'000)));
}

TEST(OdometryPoses, LifelongSpeedIsTheOdometrysWhenTheUnitHasIt) {
  pipeline::CoreMapStage map{pipeline::MapStageParams{}};
  pipeline::FrameUnit unit(local_grid_geometry(LocalGridParams{}));
  std::fill_n(unit.conflict.get(), unit.fused_grid.cells(), 0.0F);
  unit.origin = LocalOrigin{5'735'000.0, 620'000.0};
  auto step = [&](std::int64_t t_us, double x_m, std::optional<double> odo_speed) {
    unit.reference_stamp = from_micros(kT0 + t_us);
    unit.reference_pose = Pose3::Identity();
    unit.reference_pose.translation().x() = x_m;
    unit.odometry_speed_mps = odo_speed;
    map.merge(unit);
    map.lifelong(unit);
    return map.last_speed_mps();
  };
  EXPECT_DOUBLE_EQ(step(0, 0.0, std::nullopt), 0.0);
  EXPECT_DOUBLE_EQ(step(100'000, 0.5, std::nullopt), 5.0) << "from consecutive poses without odometry";
  EXPECT_DOUBLE_EQ(step(200'000, 0.5, 3.25), 3.25) << "odometry wins over the (standing) poses";
  EXPECT_DOUBLE_EQ(step(300'000, 0.5, -1.5), 1.5) << "reversing is moving";
  EXPECT_DOUBLE_EQ(step(400'000, 1.0, std::nullopt), 5.0);
}

// --- whole replays -----------------------------------------------------------------------------

constexpr std::int64_t kGapFrom = 600'000, kGapTo = 1'400'000;  // INS rows left out in between

/// Every unit's reference stamp and odometry speed.
struct SpeedProbe final : pipeline::FrameSink {
  std::map<std::int64_t, std::optional<double>> speed;
  void on_frame(const pipeline::FrameUnit& u) override { speed[to_micros(u.reference_stamp) - kT0] = u.odometry_speed_mps; }
};

fs::path temp(const std::string& name) {
  return fs::temp_directory_path() / ("evigrid_test_odometry_poses_" + name + "_" + std::to_string(::getpid()));
}

struct ReplayRun {
  fs::path out;
  SpeedProbe probe;
};

void replay(const fs::path& log, ReplayRun& r, bool odometry_from_vo, int threads) {
  tbb::global_control gc(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));
  fs::remove_all(r.out);
  config::Config cfg = small_config();
  cfg.replay.odometry_from_vo = odometry_from_vo;
  ReplayMapOptions o;
  o.log_dir = log;
  o.out_dir = r.out;
  o.extra_sinks.push_back(&r.probe);
  ASSERT_EQ(map_replay(cfg, o), 0);
}

/// trajectory.csv: t_us (from kT0) -> northing, per frame.
std::map<std::pair<std::int64_t, std::string>, double> trajectory(const fs::path& out) {
  std::ifstream in(out / "trajectory.csv");
  std::string row;
  std::getline(in, row);
  std::map<std::pair<std::int64_t, std::string>, double> rows;
  while (std::getline(in, row)) {
    const std::size_t c1 = row.find(','), c2 = row.find(',', c1 + 1);
    rows[{std::stoll(row.substr(0, c1)) - kT0, row.substr(c1 + 1, c2 - c1 - 1)}] = std::stod(row.substr(c2 + 1));
  }
  return rows;
}

class OdometryReplay : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    log_ = write_log(temp("log"), LogVariant{kGapFrom, kGapTo, /*vo=*/true});
  }
  static void TearDownTestSuite() { fs::remove_all(log_); }
  static fs::path log_;
};
fs::path OdometryReplay::log_;

TEST_F(OdometryReplay, VoBridgesTheInsGapAndGivesTheLifelongSpeed) {
  ReplayRun with{temp("vo"), {}}, without{temp("no_vo"), {}};
  replay(log_, with, true, 2);
  replay(log_, without, false, 2);
  const auto a = trajectory(with.out), b = trajectory(without.out);
  // Frames strictly inside the gap: LD-MRS at 5 + 80k ms (k = 8 … 17: 10 scans), stereo at
  // 11 + 62.5k ms (k = 10 … 22: 13 pairs).
  std::size_t in_gap = 0;
  ASSERT_FALSE(a.empty());
  // The vehicle frame's offset north of the INS line (ins.txt: 1.7132 m ahead, plus its tilt), from
  // the first frame (interpolated, before the gap).
  const double lever = a.begin()->second - (kN0 + kSpeed * 1e-6 * static_cast<double>(a.begin()->first.first));
  EXPECT_NEAR(lever, 1.7132, 0.1);
  for (const auto& [key, north] : a) {
    const bool inside = key.first > kGapFrom && key.first < kGapTo;
    if (inside) ++in_gap;
    // Dead-reckoned from the fix at 600 ms with 4 m/s: exactly on the INS line.
    EXPECT_NEAR(north, kN0 + kSpeed * 1e-6 * static_cast<double>(key.first) + lever, 1e-6)
        << key.second << " at " << key.first;
    EXPECT_EQ(b.count(key), inside ? 0U : 1U) << "without odometry a frame inside the gap is skipped";
  }
  EXPECT_EQ(in_gap, 23U);
  EXPECT_EQ(a.size(), 25U + 32U);
  EXPECT_EQ(b.size(), 25U + 32U - 23U);

  // The life-long speed: the VO's 4 m/s from the first VO row (73.5 ms) on; none before it, and
  // none at all without odometry.
  ASSERT_FALSE(with.probe.speed.empty());
  for (const auto& [t, s] : with.probe.speed) {
    if (t < 73'500) {
      EXPECT_FALSE(s) << t;
    } else {
      ASSERT_TRUE(s) << t;
      EXPECT_DOUBLE_EQ(*s, 4.0) << t;
    }
  }
  for (const auto& [t, s] : without.probe.speed) EXPECT_FALSE(s) << t;
}

TEST_F(OdometryReplay, OutputIsBitIdenticalForOneAndTwoThreads) {
  ReplayRun one{temp("t1"), {}}, two{temp("t2"), {}};
  replay(log_, one, true, 1);
  replay(log_, two, true, 2);
  for (const char* f : {"map/fused.npy", "map/laser.npy", "map/stereo.npy", "map/lifelong.png", "trajectory.csv"}) {
    const std::string x = file_bytes(one.out / f), y = file_bytes(two.out / f);
    EXPECT_FALSE(x.empty()) << f;
    EXPECT_TRUE(x == y) << f << " differs between --threads 1 and 2";
  }
  EXPECT_EQ(one.probe.speed, two.probe.speed);
}

}  // namespace
}  // namespace evigrid::cli
