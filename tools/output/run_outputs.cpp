// The run's output sinks (see run_outputs.hpp).
#include "tools/output/run_outputs.hpp"

#include <algorithm>
#include <stdexcept>
#include <system_error>
#include <utility>

#include <spdlog/spdlog.h>

#include "evigrid/atomic_file.hpp"
#include "evigrid/map_store.hpp"

namespace evigrid::output {

MapSaveSink::MapSaveSink(const pipeline::CoreMapStage& map, const std::filesystem::path& file, double interval_s)
    : map_(map), file_(file), interval_s_(interval_s) {}

void MapSaveSink::on_frame(const pipeline::FrameUnit& unit) {
  if (unit.origin) origin_ = unit.origin;
  if (interval_s_ <= 0.0) return;
  if (!last_save_) {
    last_save_ = unit.reference_stamp;
    return;
  }
  if (to_seconds(unit.reference_stamp - *last_save_) >= interval_s_) {
    save();
    last_save_ = unit.reference_stamp;
  }
}

void MapSaveSink::on_finish() { save(); }

void MapSaveSink::save() {
  if (!origin_) return;  // no frame reached the map: nothing to keep
  if (saves_ + failures_ == 0) {
    // A run killed during a save left its temporary file beside the map (the map itself intact):
    // removed before the first save of this one, so a vehicle's crashes do not fill its disk.
    for (const std::filesystem::path& p : remove_abandoned_temporaries(file_)) {
      spdlog::info("removed {}, left by a save that was interrupted", p.string());
    }
  }
  try {
    const std::string warning =
        save_map(file_, map_.map(), map_.lifelong_layer(), MapOrigin{origin_->northing_m, origin_->easting_m});
    if (!warning.empty()) spdlog::warn("{}", warning);
    ++saves_;
    last_failed_ = false;
  } catch (const MapFileError& e) {
    // A sink must not throw; the previous file is intact (the save is atomic). Counted: the session
    // fails the run when the save at the end fails (MappingSession::finish).
    ++failures_;
    last_failed_ = true;
    spdlog::error("map save {} failed: {}", saves_ + failures_, e.what());
  }
}

std::vector<std::filesystem::path> remove_previous_run_outputs(const std::filesystem::path& out_dir) {
  namespace fs = std::filesystem;
  std::vector<fs::path> removed;
  const auto remove_file = [&removed](const fs::path& p) {
    std::error_code ec;
    if (fs::is_regular_file(fs::symlink_status(p, ec)) && fs::remove(p, ec)) removed.push_back(p);
  };
  for (const char* name : {"drive.avi", "metrics.csv", "trajectory.csv", "map_fused.png", "map_lifelong.png",
                           "eval.json", "eval_fused_errors.png", "plots/entropy.png", "plots/specificity.png",
                           "map/geometry.json", "map/fused.npy", "map/laser.npy", "map/stereo.npy",
                           "map/lifelong.png"}) {
    remove_file(out_dir / name);
  }
  // The numbered images: only names a run writes (frame_NNNNNN.png; STEM_PART.png in debug_stereo).
  for (const auto& [folder, prefix] : {std::pair<const char*, const char*>{"frames", "frame_"},
                                       std::pair<const char*, const char*>{"debug_stereo", ""}}) {
    std::error_code ec;
    fs::directory_iterator it(out_dir / folder, ec);
    if (ec) continue;
    std::vector<fs::path> images;
    for (const fs::directory_entry& e : it) {
      const std::string name = e.path().filename().string();
      if (name.size() > 4 && name.compare(name.size() - 4, 4, ".png") == 0 && name.rfind(prefix, 0) == 0) {
        images.push_back(e.path());
      }
    }
    std::sort(images.begin(), images.end());
    for (const fs::path& p : images) remove_file(p);
  }
  return removed;
}

std::filesystem::path keep_previous_map(const std::filesystem::path& out_dir,
                                        const std::optional<std::filesystem::path>& map_file) {
  namespace fs = std::filesystem;
  const fs::path map = out_dir / "map.evigmap";
  std::error_code ec;
  if (!fs::is_regular_file(fs::symlink_status(map, ec))) return {};
  if (map_file && fs::equivalent(*map_file, map, ec)) return {};  // continued in place
  const fs::path previous = out_dir / "map.evigmap.previous";
  fs::rename(map, previous, ec);
  if (ec) throw std::runtime_error(map.string() + ": cannot keep the earlier run's map as " + previous.string() + ": " + ec.message());
  return previous;
}

RunOutputs::RunOutputs(const pipeline::CoreMapStage& map, const OutputConfig& config,
                       const std::filesystem::path& out_dir) {
  if (config.metrics) metrics_ = std::make_unique<MetricsSink>(map, out_dir);
  if (config.every_n_frames > 0 || config.video) images_ = std::make_unique<FrameImageSink>(map, config, out_dir);
  saver_ = std::make_unique<MapSaveSink>(map, out_dir / "map.evigmap", config.map_save_interval_s);
}

std::vector<std::string> RunOutputs::write_failures() const {
  std::vector<std::string> out;
  const auto add = [&out](const char* what, const WriteFailures& f) {
    if (f.count() == 0) return;
    out.push_back(std::string(what) + ": " + std::to_string(f.count()) + " not written (the first: " + f.first() + ")");
  };
  if (metrics_) add("metrics and plots", metrics_->failures());
  if (images_) add("frame and map images", images_->failures());
  return out;
}

std::vector<pipeline::FrameSink*> RunOutputs::sinks() const {
  std::vector<pipeline::FrameSink*> s;
  if (metrics_) s.push_back(metrics_.get());
  if (images_) s.push_back(images_.get());
  s.push_back(saver_.get());
  return s;
}

}  // namespace evigrid::output
