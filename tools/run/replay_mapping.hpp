// `evigrid replay LOG --out DIR`: the mapping part. Opens the log, builds the session from the
// log's calibration, replays every stream through the pipeline (lossless, or paced), writes OUT.
#pragma once

#include <cstdio>
#include <filesystem>
#include <functional>
#include <optional>
#include <vector>

#include "drivers/replay/replay_driver.hpp"
#include "drivers/replay/robotcar_reader.hpp"
#include "tools/config/config.hpp"
#include "tools/output/run_manifest.hpp"
#include "tools/run/mapping_session.hpp"

namespace evigrid::cli {

struct ReplayMapOptions {
  std::filesystem::path log_dir;
  std::filesystem::path out_dir;
  std::optional<bool> realtime;  // overrides replay.realtime
  std::optional<double> speed;   // overrides replay.speed
  std::optional<std::filesystem::path> map_file;  // --map: continue a saved map (issue 7)
  /// OUT/run.yaml and OUT/config.yaml, written once the inputs (--map above all) are loaded and
  /// checked: a refused input leaves OUT as it was. Empty: none (the bench).
  std::optional<output::RunManifest> manifest;
  int debug_stereo_every = 0;  // --debug-stereo: every Nth stereo unit's Fig. 3 images (0: off)
  std::vector<pipeline::FrameSink*> extra_sinks;  // e.g. the latency bench's probe (outlive the call)
};

/// What a replay did, for callers that measure it (the latency bench).
struct ReplayRunStats {
  double wall_s = 0.0;                 // from the driver's start to the last frame through the graph
  pipeline::PipelineCounters pipeline;
  drivers::replay::ReplayCounts driver;
  double log_duration_s = 0.0;         // first to last recorded stamp
};

/// The sensor setup a RobotCar log's calibration gives (stereo intrinsics over cfg.stereo).
SensorSetup sensors_from_calibration(const drivers::replay::Calibration& calib, const StereoParams& stereo);

/// Maps a log end to end. `progress_out` (nullptr: none) gets helper B's progress display
/// (tools/progress.hpp) while the log is replayed, then the counts table. Returns the exit status.
int map_replay(const config::Config& cfg, const ReplayMapOptions& options, std::FILE* progress_out = nullptr,
               bool tty = false, ReplayRunStats* stats = nullptr);

}  // namespace evigrid::cli
