// Config section `pipeline`: every key read, ranges enforced with the key named, unknown keys refused.
#include <string>

#include <gtest/gtest.h>

#include "tools/config/config.hpp"

namespace evigrid::config {
namespace {

Config parse(const std::string& yaml) {
  Config cfg = default_config();
  ConfigNode root = parse_yaml(yaml, "test.yaml");
  read_config(root, cfg);
  return cfg;
}

TEST(PipelineConfig, ReadsEveryKey) {
  const Config c = parse(
      "pipeline:\n  laser_slots: 5\n  stereo_slots: 4\n  ins_slots: 33\n  odometry_slots: 34\n  max_in_flight: 2\n"
      "  laser_max_points: 100\n  stereo_max_width: 640\n  stereo_max_height: 480\n  stereo_concurrency: 3\n"
      "  laser_concurrency: 0\n  fusion_concurrency: 1\n  pair_tolerance_ms: 12.5\n  live_max_pending: 7\n");
  const pipeline::PipelineConfig& p = c.pipeline;
  EXPECT_EQ(p.laser_slots, 5U);
  EXPECT_EQ(p.stereo_slots, 4U);
  EXPECT_EQ(p.ins_slots, 33U);
  EXPECT_EQ(p.odometry_slots, 34U);
  EXPECT_EQ(p.max_in_flight, 2U);
  EXPECT_EQ(p.laser_max_points, 100U);
  EXPECT_EQ(p.stereo_max_width, 640);
  EXPECT_EQ(p.stereo_max_height, 480);
  EXPECT_EQ(p.stereo_concurrency, 3);
  EXPECT_EQ(p.laser_concurrency, 0);
  EXPECT_EQ(p.fusion_concurrency, 1);
  EXPECT_DOUBLE_EQ(p.pair_tolerance_ms, 12.5);
  EXPECT_EQ(p.live_max_pending, 7U);
}

TEST(PipelineConfig, OutOfRangeValueNamesTheKey) {
  try {
    parse("pipeline:\n  max_in_flight: 0\n");
    FAIL() << "accepted max_in_flight 0";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("pipeline.max_in_flight"), std::string::npos) << e.what();
  }
}

TEST(PipelineConfig, UnknownKeyIsRefused) { EXPECT_THROW(parse("pipeline:\n  max_inflight: 3\n"), ConfigError); }

}  // namespace
}  // namespace evigrid::config
