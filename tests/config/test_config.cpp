// Config reading: errors name file, line and key; every shipped config file loads.
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "tests/config/config_test_util.hpp"
#include "tools/config/config.hpp"

namespace evigrid::config {
namespace {

using test::error_of;

TEST(Config, UnknownKeyIsAnErrorNamingFileLineAndKey) {
  const std::string e = error_of("general:\n  log_level: info\n  treads: 2\n");
  EXPECT_NE(e.find("test.yaml:3"), std::string::npos) << e;
  EXPECT_NE(e.find("general.treads"), std::string::npos) << e;
}

TEST(Config, UnknownSectionIsAnError) {
  const std::string e = error_of("nonsense:\n  a: 1\n");
  EXPECT_NE(e.find("test.yaml:1"), std::string::npos) << e;
  EXPECT_NE(e.find("nonsense"), std::string::npos) << e;
}

TEST(Config, WrongTypeIsAnError) {
  const std::string e = error_of("general:\n  threads: many\n");
  EXPECT_NE(e.find("test.yaml:2"), std::string::npos) << e;
  EXPECT_NE(e.find("general.threads"), std::string::npos) << e;
  EXPECT_NE(e.find("integer"), std::string::npos) << e;
}

TEST(Config, OutOfRangeIsAnError) {
  const std::string e = error_of("general:\n  threads: 1000\n");
  EXPECT_NE(e.find("out of range"), std::string::npos) << e;
  EXPECT_NE(e.find("general.threads"), std::string::npos) << e;
}

TEST(Config, BadChoiceIsAnError) {
  const std::string e = error_of("general:\n  log_level: loud\n");
  EXPECT_NE(e.find("general.log_level"), std::string::npos) << e;
  EXPECT_NE(e.find("not one of"), std::string::npos) << e;
}

TEST(Config, SyntaxErrorNamesTheLine) {
  const std::string e = error_of("general:\n  threads: [1,\n");
  EXPECT_NE(e.find("test.yaml:"), std::string::npos) << e;
  EXPECT_NE(e.find("syntax"), std::string::npos) << e;
}

TEST(Config, AKeyWrittenTwiceIsAnErrorNamingBothLines) {
  // A parser keeps one of the two: the one meant to count might be the one ignored.
  const std::string e = error_of("laser:\n  lambda: 0.5\n  max_range_m: 30\n  lambda: 0.6\n");
  EXPECT_NE(e.find("test.yaml:4: key 'laser.lambda' appears twice (also at line 2)"), std::string::npos) << e;
  const std::string top = error_of("laser:\n  lambda: 0.5\nfusion:\n  min_alpha: 0.1\nlaser:\n  lambda: 0.6\n");
  EXPECT_NE(top.find("test.yaml:5: key 'laser' appears twice (also at line 1)"), std::string::npos) << top;
}

TEST(Config, AKeyThatIsNotANameIsAnErrorNamingTheLine) {
  const std::string list = error_of("[1, 2]: 3\n");
  EXPECT_NE(list.find("test.yaml:1: a key under '(top level)' is not a name (a list, a mapping or empty)"), std::string::npos)
      << list;
  const std::string map = error_of("laser:\n  ? {a: 1}\n  : 2\n");
  EXPECT_NE(map.find("test.yaml:2: a key under 'laser' is not a name"), std::string::npos) << map;
  const std::string empty = error_of("~: 1\n");
  EXPECT_NE(empty.find("test.yaml:1: a key under '(top level)' is not a name"), std::string::npos) << empty;
}

TEST(Config, EvalKeysAreRead) {
  const Config c = test::read_yaml(
      "eval: {occupied_threshold: 0.6, observed_threshold: 0.9, tolerance_m: 0.3, min_seen_frames: 10,\n"
      "       min_seen_moving_s: 1.0, unhit_near_m: 15, min_seen_vacated_frames: 4, distance_band_m: 1.5,\n"
      "       distance_bands: 6}\n");
  EXPECT_DOUBLE_EQ(c.eval.occupied_threshold, 0.6);
  EXPECT_DOUBLE_EQ(c.eval.observed_threshold, 0.9);
  EXPECT_DOUBLE_EQ(c.eval.tolerance_m, 0.3);
  EXPECT_EQ(c.eval.min_seen_frames, 10);
  EXPECT_DOUBLE_EQ(c.eval.min_seen_moving_s, 1.0);
  EXPECT_DOUBLE_EQ(c.eval.unhit_near_m, 15.0);
  EXPECT_EQ(c.eval.min_seen_vacated_frames, 4);
  EXPECT_DOUBLE_EQ(c.eval.distance_band_m, 1.5);
  EXPECT_EQ(c.eval.distance_bands, 6);
  EXPECT_NE(error_of("eval:\n  distance_bands: 0\n").find("eval.distance_bands"), std::string::npos);
  EXPECT_NE(error_of("eval:\n  distance_band_m: 0\n").find("eval.distance_band_m"), std::string::npos);
}

TEST(Config, CameraFreeSpaceKeysAreRead) {
  ConfigNode ok = parse_yaml("stereo:\n  model:\n    free_space: true\n    free_margin_px: 0.3\n", "t.yaml");
  Config cfg = default_config();
  read_config(ok, cfg);
  EXPECT_TRUE(cfg.stereo.model.free_space);
  EXPECT_DOUBLE_EQ(cfg.stereo.model.free_margin_px, 0.3);
  EXPECT_NE(error_of("stereo:\n  model:\n    free_confidence: 1.5\n").find("stereo.model.free_confidence"),
            std::string::npos);
}

TEST(Config, UDisparityMergeKeyIsRead) {
  EXPECT_DOUBLE_EQ(default_config().stereo.model.udisp_merge_px, 0.0) << "built-in default: the seed's bins";
  Config cfg = default_config();
  ConfigNode node = parse_yaml("stereo:\n  model:\n    udisp_merge_px: 0.5\n", "t.yaml");
  read_config(node, cfg);
  EXPECT_DOUBLE_EQ(cfg.stereo.model.udisp_merge_px, 0.5);
  for (const char* bad : {"stereo:\n  model:\n    udisp_merge_px: 1.5\n", "stereo:\n  model:\n    udisp_merge_px: -0.1\n",
                          "stereo:\n  model:\n    udisp_merge_px: half\n"}) {
    EXPECT_NE(error_of(bad).find("stereo.model.udisp_merge_px"), std::string::npos) << bad;
  }
}

TEST(Config, SeeThroughAndPeakSpreadKeysAreRead) {
  Config off = default_config();
  EXPECT_FALSE(off.stereo.model.peak_spread);
  EXPECT_EQ(off.stereo.model.see_through_slices, 0);
  EXPECT_DOUBLE_EQ(off.stereo.model.see_through_margin_px, 0.1);
  ConfigNode ok = parse_yaml(
      "stereo:\n  model:\n    peak_spread: true\n    see_through_slices: 7\n    see_through_margin_px: 0.05\n", "t.yaml");
  Config cfg = default_config();
  read_config(ok, cfg);
  EXPECT_TRUE(cfg.stereo.model.peak_spread);
  EXPECT_EQ(cfg.stereo.model.see_through_slices, 7);
  EXPECT_DOUBLE_EQ(cfg.stereo.model.see_through_margin_px, 0.05);
  EXPECT_NE(error_of("stereo:\n  model:\n    see_through_margin_px: -0.1\n").find("stereo.model.see_through_margin_px"),
            std::string::npos);
  for (const char* bad : {"stereo:\n  model:\n    see_through_slices: 33\n", "stereo:\n  model:\n    see_through_slices: -1\n",
                          "stereo:\n  model:\n    see_through_slices: 2.5\n", "stereo:\n  model:\n    peak_spread: maybe\n"}) {
    const std::string e = error_of(bad);
    EXPECT_TRUE(e.find("stereo.model.see_through_slices") != std::string::npos ||
                e.find("stereo.model.peak_spread") != std::string::npos)
        << bad << " -> " << e;
  }
}

TEST(Config, ValuesOverrideDefaults) {
  ConfigNode root = parse_yaml("general:\n  threads: 3\n  log_level: warn\n", "t.yaml");
  Config cfg = default_config();
  read_config(root, cfg);
  EXPECT_EQ(cfg.general.threads, 3);
  EXPECT_EQ(cfg.general.log_level, "warn");
}

TEST(Config, MissingFileIsAnErrorNamingIt) {
  try {
    load_config("/nonexistent/evigrid.yaml");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/evigrid.yaml"), std::string::npos);
  }
}

TEST(CanSection, ReadsSignalsWithHexIdsAndByteOrder) {
  ConfigNode root = parse_yaml(
      "can:\n  interface: vcan1\n  odometry:\n    speed:\n      id: 0x0B4\n      start_byte: 2\n"
      "      byte_order: little\n      signed: false\n      scale: 0.005\n",
      "t.yaml");
  Config cfg = default_config();
  read_config(root, cfg);
  EXPECT_EQ(cfg.can.interface, "vcan1");
  EXPECT_EQ(cfg.can.odometry.speed.id, 0x0B4U);
  EXPECT_EQ(cfg.can.odometry.speed.start_byte, 2);
  EXPECT_EQ(cfg.can.odometry.speed.order, drivers::can::ByteOrder::kLittleEndian);
  EXPECT_FALSE(cfg.can.odometry.speed.is_signed);
  EXPECT_DOUBLE_EQ(cfg.can.odometry.speed.scale, 0.005);
  // Untouched signal keeps the LD-MRS ego-motion default.
  EXPECT_EQ(cfg.can.odometry.yaw_rate.id, 0x306U);
}

TEST(CanSection, ReadsTheScannersBaseIdAndTheEgoMotionInterval) {
  EXPECT_EQ(default_config().can.ldmrs_base_id, 0x500U);
  EXPECT_DOUBLE_EQ(default_config().can.ego_motion_min_interval_s, 0.02);
  ConfigNode root = parse_yaml("can:\n  ldmrs_base_id: 0x600\n  ego_motion_min_interval_s: 0.1\n", "t.yaml");
  Config cfg = default_config();
  read_config(root, cfg);
  EXPECT_EQ(cfg.can.ldmrs_base_id, 0x600U);
  EXPECT_DOUBLE_EQ(cfg.can.ego_motion_min_interval_s, 0.1);
  // The status frame sits at base + 0xF, which must stay an 11-bit id.
  EXPECT_NE(error_of("can:\n  ldmrs_base_id: 0x7F1\n").find("can.ldmrs_base_id"), std::string::npos);
  EXPECT_NE(error_of("can:\n  ego_motion_min_interval_s: -1\n").find("can.ego_motion_min_interval_s"),
            std::string::npos);
}

TEST(CanSection, RefusesBadSignals) {
  EXPECT_NE(error_of("can:\n  odometry:\n    speed:\n      id: 0x900\n").find("can.odometry.speed.id"),
            std::string::npos);
  EXPECT_NE(error_of("can:\n  odometry:\n    speed:\n      scale: 0\n").find("can.odometry.speed.scale"),
            std::string::npos);
  EXPECT_NE(error_of("can:\n  odometry:\n    speed:\n      offset: .nan\n").find("can.odometry.speed.offset"),
            std::string::npos);
  EXPECT_NE(error_of("can:\n  odometry:\n    yaw_rate:\n      offset: .inf\n").find("must be a finite number"),
            std::string::npos);
  EXPECT_NE(error_of("can:\n  odometry:\n    yaw_rate:\n      byte_order: middle\n").find("not one of"),
            std::string::npos);
  EXPECT_NE(error_of("can:\n  odometry:\n    yaw_rate:\n      start_byte: 63\n      length_bytes: 2\n")
                .find("past the end"),
            std::string::npos);
}

TEST(Config, EveryShippedConfigFileLoads) {
  const std::filesystem::path src = EVIGRID_SOURCE_DIR;
  int count = 0;
  for (const auto& entry : std::filesystem::directory_iterator(src / "config")) {
    if (entry.path().extension() != ".yaml") continue;
    SCOPED_TRACE(entry.path().string());
    EXPECT_NO_THROW(load_config(entry.path())) << entry.path();
    ++count;
  }
  EXPECT_GE(count, 3) << "config/ should ship sim.yaml, robotcar.yaml and live.yaml";
}

}  // namespace
}  // namespace evigrid::config
