// Writes a simulated drive: the RobotCar-format log (ldmrs/, stereo/, gps/ins.csv, extrinsics/,
// models/) through drivers/record's writer, and the ground truth under DIR/ground_truth/.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>

#include "tools/sim/scene.hpp"
#include "tools/sim/sim_options.hpp"

namespace evigrid::sim {

/// The scene an options set describes (scenario, seed, duration, image size, noise, truth grid).
Scene scene_from_options(const SimOptions& options);

struct SimSummary {
  std::uint64_t ldmrs_scans = 0;
  std::uint64_t ldmrs_points = 0;
  std::uint64_t stereo_pairs = 0;
  std::uint64_t ins_rows = 0;
  std::uint64_t obstacles = 0;
  std::uint64_t obstacles_never_hit = 0;  // static obstacles in view with laser_hits == 0
  double seconds = 0.0;                   // wall-clock generation time
};

/// Progress: fraction done in [0, 1] and the simulated time reached [s].
using SimProgress = std::function<void(double fraction, double sim_time_s)>;

/// Simulates `scene` into `out_dir`. Throws (WriteError / runtime_error naming the path) on failure.
SimSummary write_simulation(const Scene& scene, const std::filesystem::path& out_dir, int png_compression = 1,
                            const SimProgress& progress = {});

}  // namespace evigrid::sim
