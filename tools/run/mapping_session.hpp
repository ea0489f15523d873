// A mapping run, composed: the core models built from the config, the pipeline over them, the
// trajectory sink and, at the end, OUT/map/. Shared by `evigrid replay` and `evigrid run`
// (and the bench): the subcommand owns the drivers and hands them session.pipeline().publishers().
#pragma once

#include <atomic>
#include <exception>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "evigrid/map_store.hpp"
#include "evigrid/pose_track.hpp"
#include "evigrid/stereo_params.hpp"
#include "evigrid/stereo_prepare.hpp"
#include "pipeline/core_stages.hpp"
#include "pipeline/dead_reckoning.hpp"
#include "pipeline/pipeline.hpp"
#include "tools/config/config.hpp"
#include "tools/output/map_writer.hpp"
#include "tools/output/run_outputs.hpp"
#include "tools/run/stop_target.hpp"

namespace evigrid::cli {

/// What the sensors' calibration says (from the log folder, or from config for live sensors).
struct SensorSetup {
  Pose3 T_vehicle_ldmrs = Pose3::Identity();
  Pose3 T_vehicle_ins = Pose3::Identity();
  StereoParams stereo;  // camera intrinsics/baseline filled from the calibration
  RemapTables maps;     // empty: images already rectified
  /// Poses: INS fixes through PoseTrack (replay), or dead reckoning from odometry (live without
  /// an INS), or none at all: a vehicle standing at the origin.
  enum class PoseInput : std::uint8_t { kIns, kOdometry, kStationary };
  PoseInput poses = PoseInput::kIns;
};

class MappingSession {
 public:
  MappingSession(const config::Config& cfg, pipeline::Mode mode, const SensorSetup& sensors,
                 const std::filesystem::path& out_dir);
  ~MappingSession();
  MappingSession(const MappingSession&) = delete;
  MappingSession& operator=(const MappingSession&) = delete;

  [[nodiscard]] pipeline::Pipeline& pipeline() { return *pipeline_; }
  /// Adds a per-frame sink before start() (the sink must outlive the session).
  void add_sink(pipeline::FrameSink* sink);
  /// --map FILE: continue a saved map (map_store.hpp) that load_map() already read from `map_file`
  /// with the configured tiling: its layers, life-long layer and clock, and its world origin. Call
  /// before start(). The caller loads the file before it writes anything under --out (so a refused
  /// map leaves the folder as it was) and before it builds the session (which opens the CSV files).
  void continue_from(StoredMap stored, const std::filesystem::path& map_file);

  /// Starts the pipeline. Call once the sinks are added.
  void start();
  /// From any thread (the signal watcher): drivers see acquire() == nullptr, frames in flight
  /// finish. Safe before start() (the pipeline then stops as soon as it starts).
  void request_stop();
  [[nodiscard]] bool stop_requested() const { return stop_requested_.load(); }
  /// After pipeline().wait(): writes OUT/map/ and logs a summary of the counters. Throws one
  /// std::runtime_error naming every output that failed: its own, and `more_failures` (outputs the
  /// caller added, such as the --debug-stereo images).
  void finish(std::vector<std::string> more_failures = {});

  [[nodiscard]] const pipeline::CoreMapStage& map_stage() const { return map_; }

 private:
  std::filesystem::path out_dir_;
  PoseTrack track_;
  pipeline::PoseTrackSource poses_;
  pipeline::DeadReckoningPoses dead_reckoning_;
  pipeline::CoreLaserStage laser_;
  pipeline::CoreStereoStage stereo_;
  pipeline::CoreFusionStage fusion_;
  pipeline::CoreMapStage map_;
  output::TrajectoryWriter trajectory_;
  pipeline::PipelineStages stages_;
  pipeline::PipelineParams params_;
  std::unique_ptr<pipeline::Pipeline> pipeline_;
  std::atomic<pipeline::Pipeline*> running_{nullptr};
  std::atomic<bool> stop_requested_{false};
  LifelongParams lifelong_params_;
  std::unique_ptr<output::RunOutputs> outputs_;  // images, video, metrics, OUT/map.evigmap
};

/// SIGINT/SIGTERM -> `on_signal` (once), from a watcher thread: handlers do nothing but the
/// signals are blocked in every thread and taken with sigtimedwait. Construct it before any other
/// thread so that they all inherit the mask.
class SignalWatcher {
 public:
  explicit SignalWatcher(std::function<void()> on_signal);
  ~SignalWatcher();
  SignalWatcher(const SignalWatcher&) = delete;
  SignalWatcher& operator=(const SignalWatcher&) = delete;
  [[nodiscard]] bool signalled() const { return signalled_.load(); }

 private:
  std::function<void()> on_signal_;
  std::atomic<bool> done_{false};
  std::atomic<bool> signalled_{false};
  std::thread thread_;
};

/// Joins a thread that feeds `session` when it leaves scope, on every path: a std::thread destroyed
/// unjoined is std::terminate. Leaving by an exception, it first stops the session, which releases
/// a driver blocked on a full channel, so the exception reaches main() as an error and exit 1.
class JoinOnExit {
 public:
  JoinOnExit(std::thread& thread, MappingSession& session) : thread_(thread), session_(session) {}
  ~JoinOnExit() {
    if (!thread_.joinable()) return;
    if (std::uncaught_exceptions() > 0) session_.request_stop();
    thread_.join();
  }
  JoinOnExit(const JoinOnExit&) = delete;
  JoinOnExit& operator=(const JoinOnExit&) = delete;

 private:
  std::thread& thread_;
  MappingSession& session_;
};

/// The session a SignalWatcher stops (stop_target.hpp).
using StopTarget = BasicStopTarget<MappingSession>;

}  // namespace evigrid::cli
