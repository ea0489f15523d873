// Config section `camera`: values reach CameraConfig; bad values name file, line and key.
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "tests/config/config_test_util.hpp"
#include "tools/config/config.hpp"

namespace evigrid::config {
namespace {

std::string error_of(const std::string& yaml) { return test::error_of(yaml, "cam.yaml"); }
Config read(const std::string& yaml) { return test::read_yaml(yaml, "cam.yaml"); }

TEST(CameraConfig, ValuesReachTheDriverConfig) {
  const Config cfg = read(
      "camera:\n"
      "  layout: side_by_side\n"
      "  left: GV01\n"
      "  pixel_format: BayerRG8\n"
      "  region: {x_px: 2, y_px: 4, width_px: 640, height_px: 240}\n"
      "  frame_rate_hz: 12.5\n"
      "  exposure_us: 800\n"
      "  gain_db: 2.5\n"
      "  trigger: Line1\n"
      "  stream_buffers: 3\n"
      "  pair_tolerance_us: 100\n"
      "  frame_timeout_ms: 700\n"
      "  reopen_initial_ms: 10\n"
      "  reopen_max_ms: 20\n"
      "  packet_resend: false\n");
  const drivers::gige::CameraConfig& c = cfg.camera;
  EXPECT_EQ(c.layout, drivers::gige::StereoLayout::kSideBySide);
  EXPECT_EQ(c.left, "GV01");
  EXPECT_EQ(c.pixel_format, "BayerRG8");
  EXPECT_EQ(c.region.x_px, 2);
  EXPECT_EQ(c.region.y_px, 4);
  EXPECT_EQ(c.region.width_px, 640);
  EXPECT_EQ(c.region.height_px, 240);
  EXPECT_DOUBLE_EQ(c.frame_rate_hz, 12.5);
  EXPECT_DOUBLE_EQ(c.exposure_us, 800.0);
  EXPECT_DOUBLE_EQ(c.gain_db, 2.5);
  EXPECT_EQ(c.trigger, "Line1");
  EXPECT_EQ(c.stream_buffers, 3);
  EXPECT_EQ(c.pair_tolerance_us, 100);
  EXPECT_EQ(c.frame_timeout_ms, 700);
  EXPECT_EQ(c.reopen_initial_ms, 10);
  EXPECT_EQ(c.reopen_max_ms, 20);
  EXPECT_FALSE(c.packet_resend);
}

TEST(CameraConfig, BadValuesNameTheKey) {
  struct Case {
    const char* yaml;
    const char* key;
  };
  for (const Case& k : {
           Case{"camera:\n  pixel_format: RGB8\n", "camera.pixel_format"},
           Case{"camera:\n  layout: three\n", "camera.layout"},
           Case{"camera:\n  stream_buffers: 1\n", "camera.stream_buffers"},
           Case{"camera:\n  pair_tolerance_us: -1\n", "camera.pair_tolerance_us"},
           Case{"camera:\n  region: {width_px: 640}\n", "camera.region.width_px"},
           Case{"camera:\n  layout: side_by_side\n  region: {width_px: 641, height_px: 2}\n",
                "camera.region.width_px"},
           Case{"camera:\n  layout: side_by_side\n  right: x\n", "camera.right"},
           Case{"camera:\n  trigger: software\n  frame_rate_hz: 0\n", "camera.frame_rate_hz"},
           Case{"camera:\n  reopen_initial_ms: 100\n  reopen_max_ms: 50\n", "camera.reopen_max_ms"},
           Case{"camera:\n  exposure: 3\n", "camera.exposure"},
       }) {
    const std::string e = error_of(k.yaml);
    EXPECT_NE(e.find(k.key), std::string::npos) << k.yaml << " -> " << e;
    EXPECT_NE(e.find("cam.yaml:"), std::string::npos) << e;
  }
}

/// The `camera:` block of a shipped config file (so this test does not depend on other sections).
std::string camera_block(const std::string& file) {
  std::ifstream in(file);
  std::string line;
  std::string block;
  bool inside = false;
  while (std::getline(in, line)) {
    if (!inside && line.rfind("camera:", 0) == 0) inside = true;
    else if (inside && !line.empty() && line[0] != ' ' && line[0] != '#') break;
    if (inside) block += line + "\n";
  }
  return block;
}

TEST(CameraConfig, LiveConfigDescribesACamera) {
  const std::string block = camera_block(std::string(EVIGRID_SOURCE_DIR) + "/config/live.yaml");
  ASSERT_FALSE(block.empty()) << "config/live.yaml has no camera section";
  const Config cfg = read(block);
  EXPECT_EQ(cfg.camera.pixel_format, "BayerGB8");
  EXPECT_EQ(cfg.camera.trigger, "off");
  EXPECT_GT(cfg.camera.stream_buffers, 1);
}

}  // namespace
}  // namespace evigrid::config
