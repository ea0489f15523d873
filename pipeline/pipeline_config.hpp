// Config section `pipeline`: pool sizes, stage concurrency, time association. Read by
// tools/config/pipeline_config.cpp; defaults here are the shipped ones.
#pragma once

#include <cstddef>
#include <cstdint>

namespace evigrid::pipeline {

struct PipelineConfig {
  // Slot pools, per stream: frames alive at once (being filled, queued, in the graph).
  std::size_t laser_slots = 8;
  std::size_t stereo_slots = 6;
  std::size_t ins_slots = 256;
  std::size_t odometry_slots = 256;
  // Frame units in flight in the graph (the pool the pump takes from); each holds 4 local grids.
  std::size_t max_in_flight = 4;
  // Start-up reservation of the variable parts of a slot.
  std::size_t laser_max_points = 16384;
  int stereo_max_width = 1280;   // [px]
  int stereo_max_height = 960;   // [px]
  // Concurrency of the parallel stages (0: unlimited).
  int stereo_concurrency = 2;
  int laser_concurrency = 2;
  int fusion_concurrency = 2;
  // Time association: laser and stereo frames closer than this are fused as a pair [ms].
  double pair_tolerance_ms = 25.0;
  // Live mode: unprocessed frames a stream may hold before the oldest is dropped.
  std::size_t live_max_pending = 2;
};

}  // namespace evigrid::pipeline
