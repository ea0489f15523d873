// vo/vo.csv to odometry: hand-computed speed and yaw rate per row, the sign convention, skipped rows;
// the replay driver publishes it through the odometry publisher in the merged order (odometry first
// at equal stamps), and not at all with odometry_from_vo off; a log's can/candump.log replayed as the
// odometry instead (replay.odometry_from_can).
#include <gtest/gtest.h>

#include "drivers/can/candump_log.hpp"
#include "drivers/can/ldmrs_can.hpp"
#include "drivers/replay/replay_config.hpp"
#include "drivers/replay/replay_driver.hpp"
#include "drivers/replay/vo_odometry.hpp"
#include "tests/drivers/replay/log_fixture.hpp"

namespace evigrid::drivers::replay {
namespace {
namespace fs = std::filesystem;
using evigrid::testing::kT0us;
using evigrid::testing::TempDir;

// Four rows a test can check by hand (source, destination, x y z roll pitch yaw):
//  1: 62.5 ms, 0.375 m ahead, yaw +0.0125 (right)    -> 6 m/s, yaw rate -0.2 rad/s (left positive)
//  2: 100 ms, chord (0.3, 0.4) = 0.5 m, yaw -0.01     -> 5 m/s, +0.1 rad/s
//  3: 62.5 ms, 0.125 m backwards                      -> -2 m/s, 0
//  4: source = destination                            -> skipped
// The destination of each row is the source of the row before, as in RobotCar's files.
const char* kVoCsv =
    "source_timestamp,destination_timestamp,x,y,z,roll,pitch,yaw\n"
    "1400000000062500,1400000000000000,0.375,0,0.01,0.001,0.002,0.0125\n"
    "1400000000162500,1400000000062500,0.3,0.4,0,0,0,-0.01\n"
    "1400000000225000,1400000000162500,-0.125,0,0,0,0,0\n"
    "1400000000300000,1400000000300000,0.1,0,0,0,0,0\n";

void write_vo(const fs::path& dir) {
  fs::create_directories(dir / "vo");
  testing::write_text(dir / "vo/vo.csv", kVoCsv);
}

TEST(VoOdometry, SpeedAndYawRatePerRowStampedAtTheSource) {
  TempDir dir("vo_odo_rows");
  testing::write_fixture_log(dir.path);
  write_vo(dir.path);
  const RobotcarLog log = RobotcarLog::open(dir.path);
  ASSERT_EQ(log.vo().size(), 4U);

  const VoOdometry left = odometry_from_vo(log.vo(), /*yaw_rate_left_positive=*/true);
  ASSERT_EQ(left.odometry.size(), 3U);
  EXPECT_EQ(left.skipped, 1U);
  EXPECT_EQ(left.first_skipped_line, 5U) << "the line of the skipped row, for the warning";
  EXPECT_EQ(to_micros(left.odometry[0].stamp), kT0us + 62'500);
  EXPECT_EQ(to_micros(left.odometry[1].stamp), kT0us + 162'500);
  EXPECT_EQ(to_micros(left.odometry[2].stamp), kT0us + 225'000);
  EXPECT_NEAR(left.odometry[0].speed_mps, 6.0, 1e-12);
  EXPECT_NEAR(left.odometry[0].yaw_rate_radps, -0.2, 1e-12);
  EXPECT_NEAR(left.odometry[1].speed_mps, 5.0, 1e-12);
  EXPECT_NEAR(left.odometry[1].yaw_rate_radps, 0.1, 1e-12);
  EXPECT_NEAR(left.odometry[2].speed_mps, -2.0, 1e-12);
  EXPECT_NEAR(left.odometry[2].yaw_rate_radps, 0.0, 1e-12);
  EXPECT_EQ(left.odometry[2].seq, 2U);

  const VoOdometry right = odometry_from_vo(log.vo(), /*yaw_rate_left_positive=*/false);
  ASSERT_EQ(right.odometry.size(), 3U);
  EXPECT_NEAR(right.odometry[0].yaw_rate_radps, 0.2, 1e-12);
  EXPECT_NEAR(right.odometry[1].yaw_rate_radps, -0.1, 1e-12);
  EXPECT_NEAR(right.odometry[0].speed_mps, 6.0, 1e-12);
}

struct Item {
  ReplayStream stream;
  std::int64_t t_us;
  friend bool operator==(const Item&, const Item&) = default;
};

template <class Msg>
class OrderPublisher final : public Publisher<Msg> {
 public:
  OrderPublisher(std::vector<Item>& order, ReplayStream s) : order_(order), stream_(s) {}
  Msg* acquire() override { return inner_.acquire(); }
  void publish(Msg* m) override {
    order_.push_back({stream_, to_micros(m->stamp) - kT0us});
    inner_.publish(m);
  }
  void discard(Msg* m) override { inner_.discard(m); }
  RecordingPublisher<Msg>& inner() { return inner_; }

 private:
  std::vector<Item>& order_;
  ReplayStream stream_;
  RecordingPublisher<Msg> inner_;
};

/// A log with INS at 0/20/40/60 ms, a pair at 62.5 ms (the first VO source time) and vo.csv.
void write_small_log(const fs::path& dir) {
  {
    record::RobotcarWriter w(dir);
    for (int k = 0; k < 4; ++k) w.write_ins(testing::fixture_ins(k));
    w.write_stereo(from_micros(kT0us + 62'500), testing::fixture_image(0, false), testing::fixture_image(0, true));
  }
  record::write_robotcar_calibration(dir);
  write_vo(dir);
}

TEST(VoOdometry, ReplayPublishesItAsOdometryBeforeFramesAtTheSameStamp) {
  TempDir dir("vo_odo_replay");
  write_small_log(dir.path);
  RobotcarLog log = RobotcarLog::open(dir.path);
  std::vector<Item> order;
  OrderPublisher<InsPose> ins(order, ReplayStream::kIns);
  OrderPublisher<StereoPair> stereo(order, ReplayStream::kStereo);
  OrderPublisher<Odometry> odo(order, ReplayStream::kOdometry);
  ReplayDriver driver(log, SensorPublishers{nullptr, &stereo, &ins, &odo}, {});
  while (driver.step()) {
  }
  const std::vector<Item> expected = {
      {ReplayStream::kIns, 0},          {ReplayStream::kIns, 20'000},      {ReplayStream::kIns, 40'000},
      {ReplayStream::kIns, 60'000},     {ReplayStream::kOdometry, 62'500}, {ReplayStream::kStereo, 62'500},
      {ReplayStream::kOdometry, 162'500}, {ReplayStream::kOdometry, 225'000}};
  EXPECT_EQ(order, expected);
  ASSERT_EQ(odo.inner().messages().size(), 3U);
  EXPECT_NEAR(odo.inner().messages()[1]->speed_mps, 5.0, 1e-12);
  EXPECT_NEAR(odo.inner().messages()[1]->yaw_rate_radps, 0.1, 1e-12);
  EXPECT_EQ(driver.counts()[ReplayStream::kOdometry].published, 3U);
  EXPECT_EQ(driver.vo_rows_skipped(), 1U);
}

TEST(VoOdometry, OffByOptionOrWithoutAnOdometryPublisher) {
  TempDir dir("vo_odo_off");
  write_small_log(dir.path);
  RobotcarLog log = RobotcarLog::open(dir.path);
  std::vector<Item> order;
  OrderPublisher<InsPose> ins(order, ReplayStream::kIns);
  OrderPublisher<Odometry> odo(order, ReplayStream::kOdometry);
  ReplayOptions off;
  off.odometry_from_vo = false;
  ReplayDriver d_off(log, SensorPublishers{nullptr, nullptr, &ins, &odo}, off);
  while (d_off.step()) {
  }
  EXPECT_TRUE(odo.inner().messages().empty());
  EXPECT_EQ(d_off.counts()[ReplayStream::kOdometry].scheduled, 0U);
  EXPECT_EQ(order.size(), 4U);  // the INS rows only

  ReplayDriver d_none(log, SensorPublishers{nullptr, nullptr, &ins, nullptr}, {});
  EXPECT_EQ(d_none.counts()[ReplayStream::kOdometry].scheduled, 0U);
  EXPECT_TRUE(d_none.odometry().empty());
}

/// can/candump.log of the small log: the LD-MRS ego-motion frames (the `can` section's default
/// signals) giving 3 m/s, 0.2 rad/s at 30 ms and 4 m/s at 50 ms.
void write_candump(const fs::path& dir) {
  std::string text;
  const auto line = [&](can::CanFrame f, std::int64_t offset_us) {
    f.stamp = from_micros(kT0us + offset_us);
    text += can::format_candump_line(f, "can0") + "\n";
  };
  line(can::encode_ego_velocity(3.0), 25'000);
  line(can::encode_ego_yaw_rate(0.2), 30'000);
  line(can::encode_ego_velocity(4.0), 50'000);
  fs::create_directories(dir / "can");
  testing::write_text(dir / can::kLogCandumpFile, text);
}

TEST(CanOdometry, ALogsCandumpIsReplayedAsTheOdometryInsteadOfVo) {
  TempDir dir("can_odo_replay");
  write_small_log(dir.path);
  write_candump(dir.path);
  RobotcarLog log = RobotcarLog::open(dir.path);
  const can::CanConfig can_cfg;
  const ReplayOptions ro = replay_options(ReplayConfig{}, log, &can_cfg);
  ASSERT_TRUE(ro.can_odometry.has_value());
  std::vector<Item> order;
  OrderPublisher<Odometry> odo(order, ReplayStream::kOdometry);
  ReplayDriver driver(log, SensorPublishers{nullptr, nullptr, nullptr, &odo}, ro);
  while (driver.step()) {
  }
  const std::vector<Item> expected = {{ReplayStream::kOdometry, 30'000}, {ReplayStream::kOdometry, 50'000}};
  EXPECT_EQ(order, expected) << "the CAN samples only, none of vo.csv's";
  ASSERT_EQ(odo.inner().messages().size(), 2U);
  EXPECT_NEAR(odo.inner().messages()[0]->speed_mps, 3.0, 1e-9);
  EXPECT_NEAR(odo.inner().messages()[0]->yaw_rate_radps, 0.2, 1e-9);
  EXPECT_NEAR(odo.inner().messages()[1]->speed_mps, 4.0, 1e-9);
  EXPECT_EQ(driver.vo_rows_skipped(), 0U);
  EXPECT_TRUE(driver.counts().odometry_from_can);
  ASSERT_EQ(driver.odometry().size(), 2U);
}

TEST(CanOdometry, OffByOptionOrWithoutTheCanSectionVoIsUsed) {
  TempDir dir("can_odo_off");
  write_small_log(dir.path);
  write_candump(dir.path);
  RobotcarLog log = RobotcarLog::open(dir.path);
  ReplayConfig off;
  off.odometry_from_can = false;
  const can::CanConfig can_cfg;
  EXPECT_FALSE(replay_options(off, log, &can_cfg).can_odometry.has_value());
  EXPECT_FALSE(replay_options(ReplayConfig{}, log).can_odometry.has_value());
  std::vector<Item> order;
  OrderPublisher<Odometry> odo(order, ReplayStream::kOdometry);
  ReplayDriver driver(log, SensorPublishers{nullptr, nullptr, nullptr, &odo}, replay_options(off, log, &can_cfg));
  while (driver.step()) {
  }
  EXPECT_EQ(odo.inner().messages().size(), 3U) << "vo.csv's three rows";
  EXPECT_FALSE(driver.counts().odometry_from_can);
  // A window whose end is not after its start (as --start/--end can set it) is refused by name.
  ReplayConfig bad;
  bad.start_s = 2.0;
  bad.end_s = 1.0;
  try {
    (void)replay_options(bad, log);
    FAIL() << "an end before the start was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("replay.end_s"), std::string::npos) << e.what();
  }
  // A log without can/candump.log: nothing to decode, vo.csv as before.
  TempDir plain("can_odo_none");
  write_small_log(plain.path);
  RobotcarLog plain_log = RobotcarLog::open(plain.path);
  EXPECT_FALSE(replay_options(ReplayConfig{}, plain_log, &can_cfg).can_odometry.has_value());
}

}  // namespace
}  // namespace evigrid::drivers::replay
