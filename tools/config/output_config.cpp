// Config section `output`: frame images, video, metrics and map saving (tools/output/output_config.hpp).
#include "tools/config/sections.hpp"

namespace evigrid::config {

void read_output(ConfigNode node, output::OutputConfig& c) {
  node.get("every_n_frames", c.every_n_frames, 0, 1'000'000);
  node.get("side_by_side", c.side_by_side);
  node.get("video", c.video);
  node.get("video_fps", c.video_fps, 0.1, 240.0);
  node.get("window_half_extent_m", c.window_half_extent_m, 1.0, 1000.0);
  node.get("panel_px", c.panel_px, 32, 2048);
  node.get("metrics", c.metrics);
  node.get("map_save_interval_s", c.map_save_interval_s, 0.0, 1e6);
  node.finish();
}

}  // namespace evigrid::config
