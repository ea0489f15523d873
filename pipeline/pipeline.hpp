// The real-time pipeline: per-stream channels (slot pools + SPSC rings) that the drivers publish
// into, a pump thread (ring consumer, pose lookup and laser/stereo pairing: time_association.hpp)
// feeding one oneTBB flow graph (wired in pipeline/graph.cpp):
//
//   pump ─▶ entry(async) ─▶ split ─┬▶ stereo_prep ▶ stereo_model ─┬▶ fusion ─▶ sequencer ─▶ end
//     ▲                            └▶ laser_grid ────────────────┘   (parallel)  (seq)    (serial:
//     └───────────── free frame unit (pool of max_in_flight) ◀────────────────── merge, lifelong, sinks)
//
// Use: construct, hand publishers() to the drivers, start(); when the input ends call
// end_of_input() (any thread); for SIGINT call stop() (drivers see acquire() == nullptr, frames in
// flight finish); then wait() on the thread that owns the TBB arena (it runs graph tasks).
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <thread>
#include <vector>

#include "evigrid/geometry.hpp"
#include "evigrid/grid.hpp"
#include "evigrid/publisher.hpp"
#include "pipeline/channel.hpp"
#include "pipeline/pipeline_config.hpp"
#include "pipeline/pose_source.hpp"
#include "pipeline/sink.hpp"
#include "pipeline/stages.hpp"

namespace evigrid::pipeline {

struct PipelineParams {
  PipelineConfig config;
  Mode mode = Mode::kReplay;
  GridGeometry local_grid;                          // LG, SG, FG (vehicle frame)
  Pose3 scanner_in_vehicle = Pose3::Identity();     // LD-MRS extrinsic (vehicle = stereo frame)
};

/// The algorithms and the outputs. Null stages: a frame of that stream is accepted and its grid
/// stays vacuous (e.g. a laser-only run without a stereo model). The pointers must outlive the
/// pipeline. poses is required.
struct PipelineStages {
  const LaserGridStage* laser = nullptr;
  const StereoGridStage* stereo = nullptr;
  const FusionStage* fusion = nullptr;
  MapStage* map = nullptr;
  PoseSource* poses = nullptr;
  std::vector<FrameSink*> sinks;
};

struct StreamCounters {
  ChannelCounters laser;
  ChannelCounters stereo;
  ChannelCounters ins;
  ChannelCounters odometry;
};

struct PipelineCounters {
  StreamCounters streams;
  std::uint64_t units = 0;         // frame units through the serial end
  std::uint64_t pairs = 0;         // of which laser+stereo pairs
  std::uint64_t laser_alone = 0;
  std::uint64_t stereo_alone = 0;
};

class Pipeline {
 public:
  Pipeline(const PipelineParams& params, const PipelineStages& stages);
  ~Pipeline();
  Pipeline(const Pipeline&) = delete;
  Pipeline& operator=(const Pipeline&) = delete;

  /// For the drivers (a stream whose channel is not wanted may be left unused).
  [[nodiscard]] SensorPublishers publishers();
  [[nodiscard]] Channel<LaserScan>& laser_channel();
  [[nodiscard]] Channel<StereoPair>& stereo_channel();
  [[nodiscard]] Channel<InsPose>& ins_channel();
  [[nodiscard]] Channel<Odometry>& odometry_channel();

  /// Starts the pump thread.
  void start();
  /// The input is over (the replay driver returned): drain what was published, then finish.
  void end_of_input();
  /// Shutdown (signal): acquire() returns nullptr from now on; what was published still finishes.
  void stop();
  /// Runs graph tasks until every frame is through and the sinks are flushed; joins the pump.
  void wait();

  [[nodiscard]] PipelineCounters counters() const;
  [[nodiscard]] const PipelineParams& params() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace evigrid::pipeline
