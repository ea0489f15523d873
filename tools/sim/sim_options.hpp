// Settings of `evigrid sim` (config section `sim`; command-line flags override them).
#pragma once

#include <cstdint>
#include <string>

namespace evigrid::sim {

/// What the ground truth counts as observed: the ranges the mapping uses. `evigrid sim` sets them
/// from its config (laser.max_range_m; the depths the stereo model's U-disparity counts,
/// u_disparity_depth_range(), and the rows it processes); the values here are for scenes made
/// without a config.
struct TruthRanges {
  double laser_m = 50.0;       // LD-MRS echoes up to this from the scanner; a farther one observes its ray up to it
  double stereo_near_m = 0.0;  // camera pixels at least this deep (forward distance from the camera) ...
  double stereo_far_m = 40.0;  // ... and at most this deep
  double stereo_roi_top_frac = 0.0;     // ... in the image rows the stereo model processes, as
  double stereo_roi_bottom_frac = 1.0;  // fractions of the height (stereo.model.roi_*_frac)
};

struct SimOptions {
  std::string scenario = "urban";  // urban, wall, box, empty (tools/sim/README.md)
  std::uint64_t seed = 1;          // every random draw follows from it: same seed, same files
  double duration_s = 0.0;         // 0: the scenario's default (urban: 35 s)
  int image_width = 1280;          // rendered size; intrinsics scale with it (XB3: 1280 x 960)
  int image_height = 960;
  double truth_resolution_m = 0.2; // ground-truth raster cell size
  double range_noise_m = 0.03;     // LD-MRS range noise, 1 sigma
  double dropout = 0.02;           // probability that an LD-MRS return is lost
  double image_noise = 2.0;        // image noise, grey levels, 1 sigma
  int png_compression = 1;         // 0 (fastest) ... 9 (smallest)
  TruthRanges truth_ranges;        // what the ground truth counts as observed (Scene::truth_ranges)
};

}  // namespace evigrid::sim
