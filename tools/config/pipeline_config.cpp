// Config section `pipeline`: slot pools, frames in flight, stage concurrency, time association.
#include "tools/config/sections.hpp"

namespace evigrid::config {

void read_pipeline(ConfigNode node, pipeline::PipelineConfig& c) {
  node.get("laser_slots", c.laser_slots, std::size_t{2}, std::size_t{1024});
  node.get("stereo_slots", c.stereo_slots, std::size_t{2}, std::size_t{256});
  node.get("ins_slots", c.ins_slots, std::size_t{2}, std::size_t{65535});
  node.get("odometry_slots", c.odometry_slots, std::size_t{2}, std::size_t{65535});
  node.get("max_in_flight", c.max_in_flight, std::size_t{1}, std::size_t{64});
  node.get("laser_max_points", c.laser_max_points, std::size_t{1}, std::size_t{1'000'000});
  node.get("stereo_max_width", c.stereo_max_width, 16, 8192);
  node.get("stereo_max_height", c.stereo_max_height, 16, 8192);
  node.get("stereo_concurrency", c.stereo_concurrency, 0, 256);
  node.get("laser_concurrency", c.laser_concurrency, 0, 256);
  node.get("fusion_concurrency", c.fusion_concurrency, 0, 256);
  node.get("pair_tolerance_ms", c.pair_tolerance_ms, 0.0, 1000.0);
  node.get("live_max_pending", c.live_max_pending, std::size_t{1}, std::size_t{1024});
  node.finish();
}

}  // namespace evigrid::config
