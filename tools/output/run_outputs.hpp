// The user-facing outputs of a mapping run besides OUT/map/ and trajectory.csv, as per-frame sinks
// built from the `output` config section (README "Outputs"):
//   FrameImageSink  OUT/frames/*.png, OUT/drive.avi, OUT/map_lifelong.png, OUT/map_fused.png
//   MetricsSink     OUT/metrics.csv, OUT/plots/{entropy,specificity}.png
//   MapSaveSink     OUT/map.evigmap (map_store.hpp): every output.map_save_interval_s of log time
//                   and at the end, each save atomic (an interrupted save keeps the previous file)
#pragma once

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "evigrid/pose_track.hpp"
#include "pipeline/core_stages.hpp"
#include "pipeline/sink.hpp"
#include "tools/output/frame_images.hpp"
#include "tools/output/metrics.hpp"
#include "tools/output/output_config.hpp"

namespace evigrid::output {

class MapSaveSink final : public pipeline::FrameSink {
 public:
  MapSaveSink(const pipeline::CoreMapStage& map, const std::filesystem::path& file, double interval_s);
  void on_frame(const pipeline::FrameUnit& unit) override;
  void on_finish() override;
  [[nodiscard]] int saves() const { return saves_; }
  /// Saves that failed (each logged; the previous file is intact and the run goes on).
  [[nodiscard]] int failures() const { return failures_; }
  /// The last save, the one at the end, failed: the map's final state is in no file.
  [[nodiscard]] bool final_state_unsaved() const { return last_failed_; }
  [[nodiscard]] const std::filesystem::path& file() const { return file_; }

 private:
  void save();
  const pipeline::CoreMapStage& map_;
  std::filesystem::path file_;
  double interval_s_;
  std::optional<LocalOrigin> origin_;
  std::optional<Timestamp> last_save_;
  int saves_ = 0;
  int failures_ = 0;
  bool last_failed_ = false;
};

/// Removes what an earlier run left in OUT of the files a run writes (frames/frame_*.png,
/// debug_stereo/*.png, drive.avi, metrics.csv, plots/, trajectory.csv, map/ rasters, the map
/// images, and eval.json / eval_fused_errors.png, which scored that earlier map), so that nothing
/// in OUT is taken for this run's when this run does not write it (fewer frames, video or metrics
/// off, stopped early). Called once everything that can refuse the run has been read. Kept:
/// OUT/map.evigmap (it may be this run's --map; each save replaces it atomically), run.yaml and
/// config.yaml (the manifest's), and anything else in OUT. Returns what it removed.
std::vector<std::filesystem::path> remove_previous_run_outputs(const std::filesystem::path& out_dir);

/// OUT/map.evigmap of an earlier run that this run does not continue (`map_file`, this run's --map,
/// is not that file): renamed OUT/map.evigmap.previous (replacing an older one), since this run's
/// first save would replace it, and a life-long map of many drives is not lost to a forgotten
/// --map. Returns the new name, or empty when there was nothing to keep.
std::filesystem::path keep_previous_map(const std::filesystem::path& out_dir,
                                        const std::optional<std::filesystem::path>& map_file);

/// The sinks the config asks for, in the order they run.
class RunOutputs {
 public:
  RunOutputs(const pipeline::CoreMapStage& map, const OutputConfig& config, const std::filesystem::path& out_dir);
  [[nodiscard]] std::vector<pipeline::FrameSink*> sinks() const;
  [[nodiscard]] const MapSaveSink& saver() const { return *saver_; }
  /// One line per output that is incomplete (metrics.csv, plots, frame and map images), empty when
  /// everything was written; the map saves are the saver's.
  [[nodiscard]] std::vector<std::string> write_failures() const;

 private:
  std::unique_ptr<MetricsSink> metrics_;
  std::unique_ptr<FrameImageSink> images_;
  std::unique_ptr<MapSaveSink> saver_;
};

}  // namespace evigrid::output
