// Settings of `evigrid sim` (config section `sim`; command-line flags override them).
#pragma once

#include <cstdint>
#include <string>

namespace evigrid::sim {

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
  // Ranges the ground truth counts as observed (Scene::truth_laser_range_m; `evigrid sim` takes
  // them from laser.max_range_m and stereo.model.max_range_m of its config).
  double truth_laser_range_m = 50.0;
  double truth_stereo_range_m = 40.0;
};

}  // namespace evigrid::sim
