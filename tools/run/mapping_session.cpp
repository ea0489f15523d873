// The composition of a mapping run (see mapping_session.hpp).
#include "tools/run/mapping_session.hpp"

#include <malloc.h>

#include <csignal>
#include <ctime>
#include <mutex>
#include <stdexcept>

#include <spdlog/spdlog.h>

#include "evigrid/ldmrs_geometry.hpp"
#include "evigrid/local_grid.hpp"
#include "evigrid/map_store.hpp"
#include "evigrid/stereo_model.hpp"

namespace evigrid::cli {

namespace {

// Model parameters from the config sections (grid, laser, fusion, temporal, lifelong).
struct Models {
  LaserModelParams laser;
  FusionParams fusion;
  GridParams grid;
  TemporalParams temporal;
  LifelongParams lifelong;
};
Models models_from(const config::Config& cfg) {
  return Models{cfg.laser, cfg.fusion, cfg.grid, cfg.temporal, cfg.lifelong};
}

// A fixed mmap threshold for the process (glibc). By default glibc raises the threshold to the size
// of each large block freed (up to 32 MiB), so the second periodic map save's serialisation buffer
// (tens of MB) came from the heap and stayed resident after it was freed: the soak replay
// (tests/pipeline/test_soak.cpp) showed a one-off +25 MiB step at the second save. With the
// threshold fixed, blocks of 4 MiB and more are mapped and unmapped, and resident memory stays
// flat. Per-frame buffers are far smaller and allocated once, so this costs nothing per frame.
void fix_mmap_threshold() {
  static std::once_flag once;
  std::call_once(once, [] { (void)mallopt(M_MMAP_THRESHOLD, 4 << 20); });
}

// The heights the LD-MRS planes sweep (stereo_model.hpp), for the stereo model's hidden plane.
StereoParams with_laser_band(StereoParams p, const Pose3& T_vehicle_ldmrs, std::uint8_t layer_mask) {
  if (p.model.use_laser_band) {
    p.model.laser_band = laser_band_from_mounting(T_vehicle_ldmrs, layer_mask, p.camera, kLdmrsLayerToleranceRad);
    const LaserBand& b = p.model.laser_band;
    spdlog::debug("laser band: {:.2f} m {:+.4f}/m to {:.2f} m {:+.4f}/m above the ground", b.low_m, b.low_slope,
                  b.high_m, b.high_slope);
  }
  return p;
}

}  // namespace

MappingSession::MappingSession(const config::Config& cfg, pipeline::Mode mode, const SensorSetup& sensors,
                               const std::filesystem::path& out_dir)
    : out_dir_(out_dir),
      track_(cfg.poses, sensors.T_vehicle_ins),
      poses_(track_),
      dead_reckoning_(sensors.poses == SensorSetup::PoseInput::kStationary),
      laser_(models_from(cfg).laser),
      stereo_(with_laser_band(sensors.stereo, sensors.T_vehicle_ldmrs, models_from(cfg).laser.layer_mask), sensors.maps),
      fusion_(models_from(cfg).fusion, local_grid_geometry(models_from(cfg).grid.local)),
      map_(pipeline::MapStageParams{models_from(cfg).grid.global, models_from(cfg).temporal, models_from(cfg).lifelong}),
      trajectory_(out_dir / "trajectory.csv"),
      lifelong_params_(models_from(cfg).lifelong) {
  fix_mmap_threshold();
  if (cfg.temporal.stereo_independence < 1.0F) {
    spdlog::info("temporal: stereo_independence {} (each further camera frame counts as that much of an "
                 "independent one; 1 is Dempster's rule, 0 the cautious rule)",
                 cfg.temporal.stereo_independence);
  }
  params_.config = cfg.pipeline;
  params_.mode = mode;
  params_.local_grid = local_grid_geometry(models_from(cfg).grid.local);
  params_.scanner_in_vehicle = sensors.T_vehicle_ldmrs;
  stages_.laser = &laser_;
  stages_.stereo = &stereo_;
  stages_.fusion = &fusion_;
  stages_.map = &map_;
  stages_.poses = sensors.poses == SensorSetup::PoseInput::kIns ? static_cast<pipeline::PoseSource*>(&poses_)
                                                                 : &dead_reckoning_;
  stages_.sinks = {&trajectory_};
  outputs_ = std::make_unique<output::RunOutputs>(map_, cfg.output, out_dir);
  for (pipeline::FrameSink* s : outputs_->sinks()) stages_.sinks.push_back(s);
}

MappingSession::~MappingSession() = default;

void MappingSession::add_sink(pipeline::FrameSink* sink) {
  if (pipeline_) throw std::logic_error("MappingSession: add sinks before start()");
  stages_.sinks.push_back(sink);
}

void MappingSession::continue_from(StoredMap stored, const std::filesystem::path& map_file) {
  if (pipeline_) throw std::logic_error("MappingSession: continue_from() before start()");
  if (!(stored.map.params() == map_.params().global)) {
    throw std::logic_error("MappingSession: " + map_file.string() + " was loaded with another tiling");
  }
  // The file's origin becomes the world origin, so the new drive's poses land on the saved cells.
  map_.map() = std::move(stored.map);
  map_.lifelong_layer() = std::move(stored.lifelong);
  track_.set_origin(LocalOrigin{stored.origin.northing_m, stored.origin.easting_m});
  spdlog::info("continuing {} ({} tiles, origin N {} E {})", map_file.string(), map_.map().tile_count(),
               stored.origin.northing_m, stored.origin.easting_m);
}

void MappingSession::start() {
  pipeline_ = std::make_unique<pipeline::Pipeline>(params_, stages_);
  pipeline_->start();
  running_.store(pipeline_.get());
  if (stop_requested_.load()) pipeline_->stop();
}

void MappingSession::request_stop() {
  stop_requested_.store(true);
  if (pipeline::Pipeline* p = running_.load()) p->stop();
}

void MappingSession::finish(std::vector<std::string> more_failures) {
  const pipeline::PipelineCounters c = pipeline_->counters();
  const auto& s = c.streams;
  spdlog::info("mapped {} frame units ({} laser+stereo pairs, {} laser alone, {} stereo alone)", c.units, c.pairs,
               c.laser_alone, c.stereo_alone);
  spdlog::info("laser: {} published, {} dropped, {} lost for want of a slot, {} without pose", s.laser.published,
               s.laser.dropped_oldest, s.laser.dropped_no_slot, s.laser.skipped);
  spdlog::info("stereo: {} published, {} dropped, {} lost for want of a slot, {} without pose", s.stereo.published,
               s.stereo.dropped_oldest, s.stereo.dropped_no_slot, s.stereo.skipped);
  const auto st = stereo_.status_counts();
  std::uint64_t bad = 0;
  for (std::size_t i = 1; i < st.size(); ++i) bad += st[i];
  if (bad > 0) spdlog::warn("stereo: {} frames gave no evidence (no texture, no valid disparity, wrong size)", bad);
  if (poses_.refused() > 0) spdlog::warn("poses: {} INS fixes refused", poses_.refused());
  const LocalOrigin origin = stages_.poses->origin().value_or(LocalOrigin{});
  // Every output that failed is said at the end, in one error: OUT/map/ first (it refuses a map
  // too large to raster, and fails like the others on a full disk), then the sinks, then the save.
  std::vector<std::string> failed;
  try {
    output::write_map(out_dir_ / "map", map_.map(), map_.lifelong_layer(), lifelong_params_, origin);
    spdlog::info("wrote {} ({} tiles) and {}", (out_dir_ / "map").string(), map_.map().tile_count(),
                 (out_dir_ / "trajectory.csv").string());
  } catch (const std::exception& e) {
    failed.emplace_back(e.what());
  }
  const output::MapSaveSink& saver = outputs_->saver();
  if (saver.failures() > 0) {
    spdlog::warn("{}: {} of {} map saves failed", saver.file().string(), saver.failures(),
                 saver.failures() + saver.saves());
  }
  // The persistent map is what the next drive continues: a run whose final state is in no file
  // has failed, whatever else it wrote; so has one whose outputs are incomplete.
  if (trajectory_.failures().count() > 0) failed.push_back(trajectory_.failures().first());
  for (std::string& f : outputs_->write_failures()) failed.push_back(std::move(f));
  if (saver.final_state_unsaved()) {
    failed.push_back(saver.file().string() + ": the map was not saved at the end (" +
                     std::to_string(saver.failures()) + " of " + std::to_string(saver.failures() + saver.saves()) +
                     " saves failed, the reason above); the mapped state is lost");
  }
  for (std::string& f : more_failures) failed.push_back(std::move(f));
  if (!failed.empty()) {
    std::string what = failed.front();
    for (std::size_t i = 1; i < failed.size(); ++i) what += "; " + failed[i];
    throw std::runtime_error(what);
  }
}

// --- signals ---------------------------------------------------------------------------------

SignalWatcher::SignalWatcher(std::function<void()> on_signal) : on_signal_(std::move(on_signal)) {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  thread_ = std::thread([this, set] {
    const timespec timeout{0, 100'000'000};
    while (!done_.load()) {
      if (sigtimedwait(&set, nullptr, &timeout) > 0 && !signalled_.exchange(true)) {
        spdlog::warn("signal received: finishing the frames in flight, then writing the outputs");
        if (on_signal_) on_signal_();
      }
    }
  });
}

SignalWatcher::~SignalWatcher() {
  done_ = true;
  thread_.join();
}

}  // namespace evigrid::cli
