// Config sections `ldmrs` and `record`: values land in the structs, bad values name file, line and key.
#include <string>

#include <gtest/gtest.h>

#include "tests/config/config_test_util.hpp"
#include "tools/config/config.hpp"

namespace evigrid::config {
namespace {

using test::error_of;
Config parse(const std::string& yaml) { return test::read_yaml(yaml); }

TEST(LdmrsConfig, ValuesAreRead) {
  const Config c = parse(
      "ldmrs:\n  host: 10.0.0.2\n  port: 12003\n  scan_frequency_hz: 25\n  start_angle_deg: 30\n"
      "  end_angle_deg: -30\n  error_output: false\n  sync_clock: false\n  read_beam_tilt: false\n"
      "  data_timeout_s: 0\n  time_window_scans: 7\n  mounting:\n    enabled: true\n    x_m: 1.5\n"
      "record:\n  duration_s: 12\n  ldmrs: false\n  can: true\n");
  EXPECT_EQ(c.ldmrs.host, "10.0.0.2");
  EXPECT_EQ(c.ldmrs.port, 12003);
  EXPECT_EQ(c.ldmrs.scan_frequency_hz, 25.0);
  EXPECT_EQ(c.ldmrs.start_angle_deg, 30.0);
  EXPECT_EQ(c.ldmrs.end_angle_deg, -30.0);
  EXPECT_FALSE(c.ldmrs.error_output);
  EXPECT_FALSE(c.ldmrs.sync_clock);
  EXPECT_FALSE(c.ldmrs.read_beam_tilt);
  EXPECT_EQ(c.ldmrs.data_timeout_s, 0.0);
  EXPECT_EQ(c.ldmrs.time_window_scans, 7);
  EXPECT_TRUE(c.ldmrs.mounting.enabled);
  EXPECT_EQ(c.ldmrs.mounting.x_m, 1.5);
  EXPECT_EQ(c.record.duration_s, 12.0);
  EXPECT_FALSE(c.record.ldmrs);
  EXPECT_TRUE(c.record.can);
  EXPECT_FALSE(default_config().record.can);
}

TEST(LdmrsConfig, ConnectTimeoutAndClockJumpAreRead) {
  EXPECT_DOUBLE_EQ(default_config().ldmrs.connect_timeout_s, 2.0);
  EXPECT_DOUBLE_EQ(default_config().ldmrs.clock_jump_s, 0.5);
  const Config c = parse("ldmrs:\n  connect_timeout_s: 0.3\n  clock_jump_s: 2\n");
  EXPECT_DOUBLE_EQ(c.ldmrs.connect_timeout_s, 0.3);
  EXPECT_DOUBLE_EQ(c.ldmrs.clock_jump_s, 2.0);
  EXPECT_NE(error_of("ldmrs:\n  connect_timeout_s: 0\n").find("ldmrs.connect_timeout_s"), std::string::npos);
  EXPECT_NE(error_of("ldmrs:\n  clock_jump_s: 0\n").find("ldmrs.clock_jump_s"), std::string::npos);
}

TEST(LdmrsConfig, BadValuesNameFileLineAndKey) {
  std::string e = error_of("ldmrs:\n  scan_frequency_hz: 30\n");
  EXPECT_NE(e.find("test.yaml:2"), std::string::npos) << e;
  EXPECT_NE(e.find("ldmrs.scan_frequency_hz"), std::string::npos) << e;
  e = error_of("ldmrs:\n  start_angle_deg: -10\n  end_angle_deg: 10\n");
  EXPECT_NE(e.find("ldmrs.end_angle_deg"), std::string::npos) << e;
  e = error_of("ldmrs:\n  port: 70000\n");
  EXPECT_NE(e.find("ldmrs.port"), std::string::npos) << e;
  e = error_of("ldmrs:\n  backoff_initial_s: 2\n  backoff_max_s: 1\n");
  EXPECT_NE(e.find("ldmrs.backoff_max_s"), std::string::npos) << e;
  e = error_of("ldmrs:\n  mounting:\n    yaw_deg: 1\n");
  EXPECT_NE(e.find("ldmrs.mounting.yaw_deg"), std::string::npos) << e;
  e = error_of("record:\n  duration_s: -1\n");
  EXPECT_NE(e.find("record.duration_s"), std::string::npos) << e;
}

}  // namespace
}  // namespace evigrid::config
