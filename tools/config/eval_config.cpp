// Config section `eval`: how evigrid eval matches a map against ground truth.
#include "tools/config/sections.hpp"

namespace evigrid::config {

void read_eval(ConfigNode node, eval::EvalParams& p) {
  node.get("occupied_threshold", p.occupied_threshold, 0.0, 1.0);
  node.get("observed_threshold", p.observed_threshold, 0.0, 1.0);
  node.get("tolerance_m", p.tolerance_m, 0.0, 10.0);
  node.get("min_seen_frames", p.min_seen_frames, 0, 65535);
  node.get("min_seen_moving_s", p.min_seen_moving_s, 0.0, 65.0);
  node.get("unhit_near_m", p.unhit_near_m, 0.0, 1000.0);
  node.get("min_seen_vacated_frames", p.min_seen_vacated_frames, 0, 65535);
  node.get("distance_band_m", p.distance_band_m, 0.1, 1000.0);
  node.get("distance_bands", p.distance_bands, 1, 100);
  node.finish();
}

}  // namespace evigrid::config
