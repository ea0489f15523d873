// `evigrid replay` mapping (see replay_mapping.hpp).
#include "tools/run/replay_mapping.hpp"

#include <chrono>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <spdlog/spdlog.h>

#include "drivers/replay/replay_config.hpp"
#include "tools/output/stereo_debug.hpp"
#include "tools/output/run_outputs.hpp"
#include "tools/replay_pass.hpp"
#include "tools/run/stereo_rectification.hpp"

namespace evigrid::cli {

SensorSetup sensors_from_calibration(const drivers::replay::Calibration& calib, const StereoParams& stereo) {
  SensorSetup s;
  s.T_vehicle_ldmrs = calib.T_vehicle_ldmrs;
  s.T_vehicle_ins = calib.T_vehicle_ins;
  s.stereo = stereo;
  if (calib.left.fx_px > 0.0) {
    s.stereo.camera.f_px = calib.left.fx_px;
    s.stereo.camera.cx_px = calib.left.cx_px;
    s.stereo.camera.cy_px = calib.left.cy_px;
  }
  if (calib.baseline_m > 0.0) s.stereo.camera.baseline_m = calib.baseline_m;
  s.stereo.camera.camera_to_vehicle = calib.T_vehicle_stereo;
  if (calib.has_lut()) {
    s.maps = RemapTables{calib.left_map_x, calib.left_map_y, calib.right_map_x, calib.right_map_y};
    s.stereo.image.rectification = Rectification::kMaps;
  }
  // A calibration file or LUTs named in the config replace the log's own LUTs.
  if (stereo.image.rectification == Rectification::kMaps) apply_configured_rectification(s);
  return s;
}

int map_replay(const config::Config& cfg, const ReplayMapOptions& o, std::FILE* progress_out, bool tty,
               ReplayRunStats* stats) {
  namespace rp = drivers::replay;
  // Signals are blocked in every thread from here on and taken by the watcher.
  StopTarget stop_target;
  SignalWatcher signals([&stop_target] { stop_target.request_stop(); });

  rp::RobotcarLog log = rp::RobotcarLog::open(o.log_dir, rp::log_options(cfg.replay));
  rp::ReplayOptions ro = rp::replay_options(cfg.replay, log, &cfg.can);
  if (o.realtime) ro.paced = *o.realtime;
  if (o.speed) ro.speed = *o.speed;
  ro.yaw_rate_left_positive = cfg.poses.yaw_rate_left_positive;  // VO odometry in the track's convention

  // Everything that can refuse the run is read before anything is written under OUT: the session
  // opens trajectory.csv and metrics.csv for writing, and a map refused after that would leave the
  // previous run's outputs truncated.
  std::optional<StoredMap> stored;
  if (o.map_file) stored = load_map(*o.map_file, cfg.grid.global);
  const SensorSetup sensors = sensors_from_calibration(log.calibration(), cfg.stereo);
  if (o.manifest) output::write_run_manifest(o.out_dir, *o.manifest);
  if (const std::size_t n = output::remove_previous_run_outputs(o.out_dir).size(); n > 0) {
    spdlog::info("removed {} files an earlier run left in {}", n, o.out_dir.string());
  }
  if (const auto kept = output::keep_previous_map(o.out_dir, o.map_file); !kept.empty()) {
    spdlog::warn("{}: an earlier run's map, not continued (no --map of it): kept as {}",
                 (o.out_dir / "map.evigmap").string(), kept.string());
  }
  MappingSession session(cfg, pipeline::Mode::kReplay, sensors, o.out_dir);
  if (stored) session.continue_from(std::move(*stored), *o.map_file);
  for (pipeline::FrameSink* sink : o.extra_sinks) session.add_sink(sink);
  std::unique_ptr<output::StereoDebugSink> debug_stereo;
  if (o.debug_stereo_every > 0) {
    debug_stereo = std::make_unique<output::StereoDebugSink>(o.out_dir / "debug_stereo", o.debug_stereo_every);
    session.add_sink(debug_stereo.get());
  }
  session.start();
  StopTarget::Attachment attached = stop_target.attach(session);
  if (signals.signalled()) session.request_stop();

  // Odometry: vo/vo.csv when the log has it (replay.odometry_from_vo), as CAN feeds it on the vehicle.
  SensorPublishers pubs = session.pipeline().publishers();
  rp::ReplayDriver driver(log, pubs, ro);
  spdlog::info("mapping {} ({} scans, {} stereo pairs, {} INS fixes){}", o.log_dir.string(), log.ldmrs_stamps().size(),
               log.stereo_stamps().size(), log.ins().size(),
               ro.paced ? fmt::format(", paced x{}", ro.speed) : std::string(", unpaced"));
  const auto started = std::chrono::steady_clock::now();
  std::thread feeder([&] {
    if (progress_out != nullptr) {
      run_with_progress(driver, progress_out, tty, "replay");  // starts the driver, waits for its end
    } else {
      driver.start();
      driver.join();
    }
    session.pipeline().end_of_input();
  });
  {
    // Whatever wait() throws (a sink's on_finish), the feeder is stopped and joined first.
    const JoinOnExit join_feeder(feeder, session);
    session.pipeline().wait();  // this thread runs graph tasks until every frame is through
  }
  if (stats != nullptr) {
    stats->wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    stats->pipeline = session.pipeline().counters();
    stats->driver = driver.counts();
    if (!driver.schedule().empty()) {
      stats->log_duration_s =
          to_seconds(driver.schedule().back().stamp - driver.schedule().front().stamp);
    }
  }
  attached.release();
  if (progress_out != nullptr) print_replay_counts(progress_out, log, driver.counts());
  const pipeline::PipelineCounters counted = session.pipeline().counters();
  if (counted.units == 0 && !signals.signalled()) {
    // An empty map with exit 0 would pass for a mapped drive; say what the log lacked.
    const pipeline::StreamCounters& s = counted.streams;
    std::string why;
    if (log.ins().empty()) {
      why = "it has no INS fixes (" + (o.log_dir / "gps" / "ins.csv").string() + " missing or empty): no poses";
    } else if (log.ldmrs_stamps().empty() && log.stereo_stamps().empty()) {
      why = "it has no laser scans (ldmrs.timestamps) and no stereo pairs (stereo.timestamps)";
    } else {
      why = fmt::format("no frame got a pose ({} laser scans and {} stereo pairs without one; check the replay "
                        "window and the INS fixes' time span)",
                        s.laser.skipped, s.stereo.skipped);
    }
    throw std::runtime_error(o.log_dir.string() + ": no frame was mapped: " + why);
  }
  if (signals.signalled()) spdlog::info("stopped by signal after {} of {} log items", driver.processed(), driver.total());
  // Asked-for debug images that stopped being written (logged when it happened) fail the run in
  // the same error as the session's own outputs.
  std::vector<std::string> more_failures;
  if (debug_stereo && debug_stereo->frames_written() < 0) {
    more_failures.push_back((o.out_dir / "debug_stereo").string() +
                            ": the stereo debug images stopped being written (the reason above)");
  }
  session.finish(std::move(more_failures));
  return 0;
}

}  // namespace evigrid::cli
