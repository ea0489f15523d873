// Config section `output`: every key is read, bad values are refused naming the key, and the
// shipped files carry the section.
#include <string>

#include <gtest/gtest.h>

#include "tests/config/config_test_util.hpp"
#include "tools/config/config.hpp"

namespace evigrid::config {
namespace {

using test::error_of;
Config read(const std::string& yaml) { return test::read_yaml(yaml); }

TEST(OutputConfig, EveryKeyIsRead) {
  const Config c = read(R"(
output: {every_n_frames: 3, side_by_side: false, video: false, video_fps: 25, window_half_extent_m: 12.5,
         panel_px: 100, metrics: false, map_save_interval_s: 7.5}
)");
  EXPECT_EQ(c.output.every_n_frames, 3);
  EXPECT_FALSE(c.output.side_by_side);
  EXPECT_FALSE(c.output.video);
  EXPECT_DOUBLE_EQ(c.output.video_fps, 25.0);
  EXPECT_DOUBLE_EQ(c.output.window_half_extent_m, 12.5);
  EXPECT_EQ(c.output.panel_px, 100);
  EXPECT_FALSE(c.output.metrics);
  EXPECT_DOUBLE_EQ(c.output.map_save_interval_s, 7.5);
}

TEST(OutputConfig, BadValuesAreRefusedNamingTheKey) {
  EXPECT_NE(error_of("output: {every_n_frames: -1}").find("every_n_frames"), std::string::npos);
  EXPECT_NE(error_of("output: {panel_px: 4}").find("panel_px"), std::string::npos);
  EXPECT_NE(error_of("output: {map_save_interval_s: -2}").find("map_save_interval_s"), std::string::npos);
  EXPECT_NE(error_of("output: {video: maybe}").find("video"), std::string::npos);
  EXPECT_NE(error_of("output: {frames_every: 2}").find("frames_every"), std::string::npos);
}

TEST(OutputConfig, ShippedFilesCarryTheSection) {
  for (const char* f : {"sim.yaml", "robotcar.yaml", "live.yaml"}) {
    const Config c = load_config(std::filesystem::path(EVIGRID_SOURCE_DIR) / "config" / f);
    EXPECT_GT(c.output.every_n_frames, 0) << f;
    EXPECT_GT(c.output.map_save_interval_s, 0.0) << f;
  }
}

}  // namespace
}  // namespace evigrid::config
