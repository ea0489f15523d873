// Config sections `replay` and `poses`: each key reaches its struct field; bad values name the key.
#include <gtest/gtest.h>

#include "tests/config/config_test_util.hpp"
#include "tools/config/config.hpp"

namespace evigrid::config {
namespace {

std::string error_of(const std::string& yaml) { return test::error_of(yaml, "test.yaml"); }
Config read(const std::string& yaml) { return test::read_yaml(yaml, "test.yaml"); }

TEST(ReplayConfig, EveryKeyReachesItsField) {
  const Config c = read(
      "replay:\n  calibration_dir: /sdk\n  realtime: true\n  speed: 2.5\n  start_s: 3\n  end_s: 9.5\n"
      "  stereo_format: mono\n  ins_gap_warn_s: 0.5\n  odometry_from_vo: false\n  odometry_from_can: false\n"
      "poses:\n  max_gap_s: 0.25\n  require_good_solution: true\n  dead_reckoning: false\n"
      "  yaw_rate_left_positive: false\n");
  EXPECT_EQ(c.replay.calibration_dir, "/sdk");
  EXPECT_TRUE(c.replay.realtime);
  EXPECT_DOUBLE_EQ(c.replay.speed, 2.5);
  EXPECT_DOUBLE_EQ(c.replay.start_s, 3.0);
  EXPECT_DOUBLE_EQ(c.replay.end_s, 9.5);
  EXPECT_EQ(c.replay.stereo_format, PixelFormat::kMono8);
  EXPECT_DOUBLE_EQ(c.replay.ins_gap_warn_s, 0.5);
  EXPECT_FALSE(c.replay.odometry_from_vo);
  EXPECT_FALSE(c.replay.odometry_from_can);
  EXPECT_EQ(c.poses.max_gap, Micros{250'000});
  EXPECT_TRUE(c.poses.require_good_solution);
  EXPECT_FALSE(c.poses.dead_reckoning);
  EXPECT_FALSE(c.poses.yaw_rate_left_positive);
}

TEST(ReplayConfig, DefaultsAreRobotCars) {
  const Config c = default_config();
  EXPECT_FALSE(c.replay.realtime);
  EXPECT_EQ(c.replay.stereo_format, PixelFormat::kBayerGB8);
  EXPECT_TRUE(c.replay.odometry_from_vo);
  EXPECT_TRUE(c.replay.odometry_from_can);
  EXPECT_EQ(c.poses.max_gap, Micros{100'000});
}

TEST(ReplayConfig, BadValuesNameTheKey) {
  EXPECT_NE(error_of("replay:\n  speed: 0\n").find("replay.speed"), std::string::npos);
  EXPECT_NE(error_of("replay:\n  stereo_format: bayer\n").find("replay.stereo_format"), std::string::npos);
  EXPECT_NE(error_of("replay:\n  odometry_from_vo: maybe\n").find("replay.odometry_from_vo"), std::string::npos);
  EXPECT_NE(error_of("replay:\n  odometry_from_can: 2\n").find("replay.odometry_from_can"), std::string::npos);
  EXPECT_NE(error_of("replay:\n  start_s: 5\n  end_s: 2\n").find("replay.end_s"), std::string::npos);
  EXPECT_NE(error_of("poses:\n  max_gap_s: -1\n").find("poses.max_gap_s"), std::string::npos);
  const std::string e = error_of("poses:\n  max_gap: 1\n");
  EXPECT_NE(e.find("poses.max_gap"), std::string::npos) << e;
  EXPECT_NE(e.find("test.yaml:2"), std::string::npos) << e;
}

}  // namespace
}  // namespace evigrid::config
