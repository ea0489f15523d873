// `evigrid run` mapping (see live_mapping.hpp).
#include "tools/run/live_mapping.hpp"

#include <chrono>
#include <cstdint>
#include <initializer_list>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>

#include <spdlog/spdlog.h>

#include "drivers/can/socketcan_driver.hpp"
#include "drivers/common/robotcar_format.hpp"
#include "drivers/gige/stereo_driver.hpp"
#include "drivers/ldmrs/client.hpp"
#include "tools/output/run_outputs.hpp"
#include "tools/run/mapping_session.hpp"
#include "tools/run/stereo_rectification.hpp"

namespace evigrid::cli {

namespace {

/// "name value" for the first entry and every non-zero one after it: what a driver delivered and
/// every fault it counted, in one line (so a count is not only readable by a test).
std::string summary(std::initializer_list<std::pair<const char*, std::uint64_t>> fields) {
  std::string out;
  bool first = true;
  for (const auto& [name, value] : fields) {
    if (!first && value == 0) continue;
    out += fmt::format("{}{} {}", out.empty() ? "" : ", ", value, name);
    first = false;
  }
  return out;
}

void log_driver_counters(const drivers::ldmrs::LdmrsClient* ldmrs, const drivers::gige::StereoDriver* camera,
                         const drivers::can::SocketCanDriver* can) {
  if (ldmrs != nullptr) {
    const drivers::ldmrs::ClientCounters c = ldmrs->counters();
    std::uint64_t bits = 0;
    for (const std::uint64_t b : c.bits) bits += b;
    spdlog::info("LD-MRS: {}", summary({{"scans", c.scans},
                                        {"reconnects", c.reconnects},
                                        {"connect failures", c.connect_failures},
                                        {"connection drops", c.connection_drops},
                                        {"start-up failures", c.startup_failures},
                                        {"bytes skipped (resync)", c.bytes_skipped},
                                        {"malformed", c.malformed},
                                        {"unknown messages", c.unknown_types},
                                        {"error/warning messages", c.error_messages},
                                        {"error/warning bits", bits},
                                        {"failed commands", c.command_failures},
                                        {"reply timeouts", c.reply_timeouts},
                                        {"unexpected replies", c.unexpected_replies},
                                        {"scans missing by number", c.scan_gaps},
                                        {"data timeouts", c.data_timeouts},
                                        {"clock jumps", c.clock_jumps},
                                        {"scans with a bad tick scale", c.bad_tick_scale},
                                        {"scans with a bad start time", c.bad_scan_times},
                                        {"scans before the beam tilt was read", c.scans_before_parameters},
                                        {"scans refused by the pipeline", c.publisher_refused}}));
  }
  if (camera != nullptr) {
    const drivers::gige::StereoDriverCounters c = camera->counters();
    spdlog::info("camera: {}", summary({{"pairs", c.pairs},
                                        {"incomplete buffers", c.dropped_incomplete},
                                        {"unpaired frames", c.dropped_unpaired},
                                        {"bad frames", c.dropped_bad_frame},
                                        {"missing packets", c.missing_packets},
                                        {"resend requests", c.resend_requests},
                                        {"cameras lost", c.cameras_lost},
                                        {"reopens", c.reopens},
                                        {"reopen failures", c.reopen_failures},
                                        {"stream opens with short socket buffers", c.socket_buffers_short}}));
  }
  if (can != nullptr) {
    const drivers::can::CanCounters c = can->counters();
    spdlog::info("CAN: {}", summary({{"frames", c.frames},
                                     {"read errors", can->read_errors()},
                                     {"bus error frames", c.error_frames},
                                     {"LD-MRS status frames with a bit set", c.ldmrs_status_frames},
                                     {"frames too short for their signal", c.short_frames},
                                     {"ego-motion frames of another version", c.wrong_version_frames},
                                     {"odometry not published (no slot)", c.odometry_dropped}}));
  }
}

}  // namespace

int map_live(const config::Config& cfg_in, const LiveMapOptions& o) {
  config::Config cfg = cfg_in;
  if (o.ldmrs) {
    const auto colon = o.ldmrs->rfind(':');
    cfg.ldmrs.host = o.ldmrs->substr(0, colon);
    if (colon != std::string::npos) {
      const int port = std::stoi(o.ldmrs->substr(colon + 1));
      if (port <= 0 || port > 65535) throw std::invalid_argument("--ldmrs: port out of range in '" + *o.ldmrs + "'");
      cfg.ldmrs.port = static_cast<std::uint16_t>(port);
    }
  }
  if (o.camera) {
    const auto comma = o.camera->find(',');
    cfg.camera.left = o.camera->substr(0, comma);
    cfg.camera.right = comma == std::string::npos ? std::string() : o.camera->substr(comma + 1);
  }
  if (o.can) cfg.can.interface = *o.can;
  if (!o.ldmrs && !o.camera) throw std::invalid_argument("evigrid run: give at least --ldmrs HOST or --camera LEFT,RIGHT");

  StopTarget stop_target;
  SignalWatcher signals([&stop_target] { stop_target.request_stop(); });

  SensorSetup sensors;
  // With the driver's mounting on, scans arrive in the vehicle frame; otherwise in the scanner
  // frame, placed with the RobotCar SDK's LD-MRS extrinsics.
  sensors.T_vehicle_ldmrs = cfg.ldmrs.mounting.enabled ? Pose3::Identity() : drivers::robotcar::kLdmrsExtrinsics.pose();
  sensors.stereo = cfg.stereo;
  if (!apply_configured_rectification(sensors) && cfg.stereo.image.rectification == Rectification::kMaps) {
    spdlog::warn("stereo.image.rectification is maps but neither calibration nor lut_left/lut_right is set: "
                 "images are used as delivered");
  }
  sensors.poses = o.can ? SensorSetup::PoseInput::kOdometry : SensorSetup::PoseInput::kStationary;
  if (!o.can) spdlog::warn("no --can: no odometry, the vehicle is taken as standing still at the origin");

  // The map is read before anything is written under OUT (see map_replay).
  std::optional<StoredMap> stored;
  if (o.map_file) stored = load_map(*o.map_file, cfg.grid.global);
  if (o.manifest) output::write_run_manifest(o.out_dir, *o.manifest);
  if (const std::size_t n = output::remove_previous_run_outputs(o.out_dir).size(); n > 0) {
    spdlog::info("removed {} files an earlier run left in {}", n, o.out_dir.string());
  }
  if (const auto kept = output::keep_previous_map(o.out_dir, o.map_file); !kept.empty()) {
    spdlog::warn("{}: an earlier run's map, not continued (no --map of it): kept as {}",
                 (o.out_dir / "map.evigmap").string(), kept.string());
  }
  MappingSession session(cfg, pipeline::Mode::kLive, sensors, o.out_dir);
  if (stored) session.continue_from(std::move(*stored), *o.map_file);
  session.start();
  StopTarget::Attachment attached = stop_target.attach(session);
  pipeline::Pipeline& p = session.pipeline();

  std::unique_ptr<drivers::ldmrs::LdmrsClient> ldmrs;
  std::unique_ptr<drivers::gige::StereoDriver> camera;
  std::unique_ptr<drivers::can::SocketCanDriver> can;
  if (o.ldmrs) ldmrs = std::make_unique<drivers::ldmrs::LdmrsClient>(cfg.ldmrs, p.laser_channel());
  if (o.camera) camera = std::make_unique<drivers::gige::StereoDriver>(cfg.camera, p.stereo_channel());
  if (o.can) can = std::make_unique<drivers::can::SocketCanDriver>(cfg.can, &p.odometry_channel());
  if (ldmrs) ldmrs->start();
  if (camera) camera->start();
  if (can) can->start();
  spdlog::info("mapping live ({}{}{}) into {}; Ctrl-C stops", ldmrs ? "LD-MRS " : "", camera ? "stereo " : "",
               can ? "CAN" : "", o.out_dir.string());

  std::thread stopper([&] {
    const auto t0 = std::chrono::steady_clock::now();
    // Until a signal, the duration, or a stop of the session (JoinOnExit below, when wait() throws).
    while (!signals.signalled() && !session.stop_requested()) {
      if (o.duration_s > 0.0 &&
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() >= o.duration_s) {
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    session.request_stop();
    if (ldmrs) ldmrs->stop();
    if (camera) camera->stop();
    if (can) can->stop();
    p.end_of_input();
  });
  {
    const JoinOnExit join_stopper(stopper, session);  // a throwing wait() must not leave it running
    p.wait();
  }
  log_driver_counters(ldmrs.get(), camera.get(), can.get());
  attached.release();
  session.finish();
  return 0;
}

}  // namespace evigrid::cli
