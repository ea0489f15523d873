// Config section `camera`: the GigE Vision stereo head (drivers/gige/camera_config.hpp).
#include <iterator>
#include <string>
#include <vector>

#include "tools/config/sections.hpp"

namespace evigrid::config {

void read_camera(ConfigNode node, drivers::gige::CameraConfig& c) {
  using drivers::gige::StereoLayout;
  std::string layout = c.layout == StereoLayout::kTwoCameras ? "two_cameras" : "side_by_side";
  node.get_choice("layout", layout, {"two_cameras", "side_by_side"});
  c.layout = layout == "two_cameras" ? StereoLayout::kTwoCameras : StereoLayout::kSideBySide;
  node.get("left", c.left);
  node.get("right", c.right);
  if (c.layout == StereoLayout::kSideBySide && !c.right.empty()) {
    node.fail("right", "must be empty with layout side_by_side (one camera delivers both images)");
  }
  node.get_choice("pixel_format", c.pixel_format,
                  std::vector<std::string>(std::begin(drivers::gige::kPixelFormatNames),
                                           std::end(drivers::gige::kPixelFormatNames)));
  ConfigNode region = node.child("region");
  region.get("x_px", c.region.x_px, 0, 65535);
  region.get("y_px", c.region.y_px, 0, 65535);
  region.get("width_px", c.region.width_px, 0, 65535);
  region.get("height_px", c.region.height_px, 0, 65535);
  if ((c.region.width_px == 0) != (c.region.height_px == 0)) {
    region.fail("width_px", "width_px and height_px must both be 0 (keep the camera's) or both set");
  }
  if (c.layout == StereoLayout::kSideBySide && c.region.width_px % 2 != 0) {
    region.fail("width_px", "must be even with layout side_by_side (two images side by side)");
  }
  region.finish();
  node.get("frame_rate_hz", c.frame_rate_hz, 0.0, 1000.0);
  node.get("exposure_us", c.exposure_us, 0.0, 1e7);
  node.get("gain_db", c.gain_db, -1.0, 100.0);
  node.get("trigger", c.trigger);
  if (c.trigger.empty()) node.fail("trigger", "must be off, software or a trigger source name (e.g. Line0)");
  if (c.trigger == "software" && c.frame_rate_hz <= 0.0) {
    node.fail("frame_rate_hz", "must be positive with trigger software (the driver triggers at this rate)");
  }
  node.get("stream_buffers", c.stream_buffers, 2, 256);
  node.get("pair_tolerance_us", c.pair_tolerance_us, std::int64_t{0}, std::int64_t{1000000});
  node.get("frame_timeout_ms", c.frame_timeout_ms, 50, 600000);
  node.get("reopen_initial_ms", c.reopen_initial_ms, 1, 600000);
  node.get("reopen_max_ms", c.reopen_max_ms, 1, 600000);
  if (c.reopen_max_ms < c.reopen_initial_ms) node.fail("reopen_max_ms", "must be at least reopen_initial_ms");
  node.get("packet_resend", c.packet_resend);
  node.finish();
}

}  // namespace evigrid::config
