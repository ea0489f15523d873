// `evigrid run` mapping (see live_mapping.hpp).
#include "tools/run/live_mapping.hpp"

#include <chrono>
#include <memory>
#include <stdexcept>
#include <thread>

#include <spdlog/spdlog.h>

#include "drivers/can/socketcan_driver.hpp"
#include "drivers/common/robotcar_format.hpp"
#include "drivers/gige/stereo_driver.hpp"
#include "drivers/ldmrs/client.hpp"
#include "tools/run/mapping_session.hpp"
#include "tools/run/stereo_rectification.hpp"

namespace evigrid::cli {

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
    while (!signals.signalled()) {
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
  attached.release();
  session.finish();
  return 0;
}

}  // namespace evigrid::cli
