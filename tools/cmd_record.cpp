// `evigrid record --out DIR [--ldmrs HOST[:PORT]] [--camera LEFT,RIGHT] [--can IFACE] [--duration S]`:
// writes live sensors as a RobotCar-format log (ldmrs/<ts>.bin + ldmrs.timestamps, stereo/ +
// stereo.timestamps, extrinsics/ and models/; the CAN bus as can/candump.log) that `evigrid replay`
// reads back. Each live stream is a driver thread publishing into a sink that writes to one shared
// RobotcarWriter; the CAN thread writes its own candump log.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <spdlog/spdlog.h>

#include "drivers/can/candump_log.hpp"
#include "drivers/can/socketcan_driver.hpp"
#include "drivers/gige/stereo_driver.hpp"
#include "drivers/ldmrs/client.hpp"
#include "drivers/record/robotcar_writer.hpp"
#include "evigrid/publisher.hpp"
#include "tools/camera/stereo_sink.hpp"
#include "tools/cli_common.hpp"
#include "tools/output/run_manifest.hpp"
#include "tools/signal_wait.hpp"

namespace evigrid::cli {

namespace {

struct RecordArgs {
  std::string out;
  std::string ldmrs;          // HOST[:PORT]; empty: from the config
  std::string camera;         // LEFT,RIGHT (or one device for side_by_side); empty: section camera
  std::string can;            // SocketCAN interface; empty: record.can with can.interface
  double duration_s = -1.0;   // < 0: from the config
  output::RunManifest manifest;  // written to the log folder as run.yaml (+ config.yaml)
};

/// The writer shared by every stream's sink; a failed write stops the recording.
class SharedWriter {
 public:
  explicit SharedWriter(const std::string& root) : writer_(root) {}
  template <class F>
  void write(F&& f) {
    std::lock_guard lock(mutex_);
    if (error_) return;
    try {
      f(writer_);
    } catch (const std::exception& e) {
      error_ = e.what();
    }
  }
  std::optional<std::string> error() const {
    std::lock_guard lock(mutex_);
    return error_;
  }
  void close() {
    std::lock_guard lock(mutex_);
    writer_.close();
  }

 private:
  mutable std::mutex mutex_;
  drivers::record::RobotcarWriter writer_;
  std::optional<std::string> error_;
};

/// LD-MRS scans -> ldmrs/<ts>.bin. One slot reused for every scan (the driver fills it, publish()
/// writes it synchronously on the driver thread, then it is free again), so nothing is allocated
/// per scan after the first. A scan whose stamp does not increase (the time mapping restarted after
/// a reconnect) is skipped and counted: RobotCar timestamps must increase strictly.
class LdmrsSink final : public Publisher<LaserScan> {
 public:
  explicit LdmrsSink(SharedWriter& w) : writer_(w) {}
  LaserScan* acquire() override { return writer_.error() ? nullptr : &slot_; }
  void publish(LaserScan* scan) override {
    if (last_us_ && to_micros(scan->stamp) <= *last_us_) {
      drivers::count_fault(non_increasing_, "record", "LD-MRS scan with a non-increasing stamp skipped");
      return;
    }
    xyz_.resize(scan->points.size());
    for (std::size_t i = 0; i < xyz_.size(); ++i) {
      const LaserPoint& p = scan->points[i];
      xyz_[i] = Eigen::Vector3d(p.x_m, p.y_m, p.z_m);
    }
    writer_.write([&](drivers::record::RobotcarWriter& w) { w.write_ldmrs(scan->stamp, xyz_); });
    last_us_ = to_micros(scan->stamp);
    ++written_;
  }
  void discard(LaserScan*) override {}
  [[nodiscard]] std::uint64_t written() const { return written_; }
  [[nodiscard]] std::uint64_t skipped() const { return non_increasing_.count(); }

 private:
  SharedWriter& writer_;
  LaserScan slot_;
  std::vector<Eigen::Vector3d> xyz_;
  std::optional<std::int64_t> last_us_;
  std::uint64_t written_ = 0;
  drivers::RateLimitedCounter non_increasing_;
};

/// "HOST[:PORT]" into host and port (port kept when absent).
void parse_host_port(const std::string& s, std::string& host, std::uint16_t& port) {
  const auto colon = s.rfind(':');
  if (colon == std::string::npos) {
    host = s;
    return;
  }
  host = s.substr(0, colon);
  int p = -1;
  try {
    p = std::stoi(s.substr(colon + 1));
  } catch (const std::exception&) {
  }
  if (p < 1 || p > 65535) throw std::invalid_argument("--ldmrs " + s + ": the port must be 1..65535");
  port = static_cast<std::uint16_t>(p);
  if (host.empty()) throw std::invalid_argument("--ldmrs " + s + ": no host");
}

/// "--camera LEFT,RIGHT" (two cameras) or "--camera DEVICE" (side by side) into the camera config.
void parse_camera_devices(const std::string& s, drivers::gige::CameraConfig& cc) {
  const auto comma = s.find(',');
  if (comma == std::string::npos) {
    if (cc.layout != drivers::gige::StereoLayout::kSideBySide) {
      throw std::invalid_argument("--camera " + s + ": give LEFT,RIGHT (or set camera.layout: side_by_side)");
    }
    cc.left = s;
    return;
  }
  cc.layout = drivers::gige::StereoLayout::kTwoCameras;
  cc.left = s.substr(0, comma);
  cc.right = s.substr(comma + 1);
  if (cc.left.empty() || cc.right.empty() || cc.right.find(',') != std::string::npos) {
    throw std::invalid_argument("--camera " + s + ": expected LEFT,RIGHT");
  }
}

int run_record(const config::Config& cfg, const RecordArgs& a) {
  record::RecordConfig rc = cfg.record;
  drivers::ldmrs::LdmrsConfig lc = cfg.ldmrs;
  if (a.duration_s >= 0.0) rc.duration_s = a.duration_s;
  if (!a.ldmrs.empty()) {
    parse_host_port(a.ldmrs, lc.host, lc.port);
    rc.ldmrs = true;
  }
  drivers::gige::CameraConfig cc = cfg.camera;
  bool record_camera = !cc.left.empty();
  if (!a.camera.empty()) {
    parse_camera_devices(a.camera, cc);
    record_camera = true;
  }
  drivers::can::CanConfig canc = cfg.can;
  bool record_can = rc.can;
  if (!a.can.empty()) canc.interface = a.can;
  // Sensors named on the command line are exactly the ones recorded.
  if (!a.ldmrs.empty() || !a.camera.empty() || !a.can.empty()) {
    rc.ldmrs = !a.ldmrs.empty();
    record_camera = !a.camera.empty();
    record_can = !a.can.empty();
  }
  if (!rc.ldmrs && !record_camera && !record_can) {
    std::fprintf(stderr,
                 "evigrid record: nothing to record (give --ldmrs HOST[:PORT], --camera LEFT,RIGHT, --can IFACE or "
                 "set record.ldmrs / record.can)\n");
    return 2;
  }
  block_stop_signals();
  SharedWriter writer(a.out);
  output::write_run_manifest(a.out, a.manifest);
  // RobotCar stores points in the scanner frame with the mounting in extrinsics/ldmrs.txt.
  drivers::robotcar::XyzRpy ldmrs_extrinsics = drivers::robotcar::kLdmrsExtrinsics;
  if (lc.mounting.enabled) {
    const auto& m = lc.mounting;
    ldmrs_extrinsics = {m.x_m, m.y_m, m.z_m, m.roll_rad, m.pitch_rad, m.yaw_rad};
    lc.mounting.enabled = false;
  }
  drivers::record::write_robotcar_calibration(a.out, ldmrs_extrinsics);

  // The CAN bus first: a missing interface stops the recording before any other sensor starts.
  std::optional<drivers::can::CandumpWriter> can_log;
  std::optional<drivers::can::SocketCanDriver> can_bus;
  if (record_can) {
    can_bus.emplace(canc, nullptr);
    can_log.emplace(std::filesystem::path(a.out) / drivers::can::kLogCandumpFile, canc.interface);
    can_bus->set_frame_tap([&can_log](const drivers::can::CanFrame& f) { can_log->write(f); });
    can_bus->start();  // throws naming the interface when it does not exist
    spdlog::info("record: CAN {} -> {}", canc.interface, can_log->file().string());
  }
  LdmrsSink ldmrs_sink(writer);
  std::optional<drivers::ldmrs::LdmrsClient> ldmrs;
  if (rc.ldmrs) {
    ldmrs.emplace(lc, ldmrs_sink);
    ldmrs->start();
    spdlog::info("record: LD-MRS {}:{} -> {}{}", lc.host, lc.port, a.out,
                 rc.duration_s > 0 ? " for " + std::to_string(rc.duration_s) + " s" : " until interrupted");
  }
  StereoSink stereo_sink(
      [&](const StereoPair& p) { writer.write([&](drivers::record::RobotcarWriter& w) { w.write_stereo(p); }); },
      [&] { return writer.error().has_value(); });
  std::optional<drivers::gige::StereoDriver> camera;
  if (record_camera) {
    camera.emplace(cc, stereo_sink);
    camera->start();  // CameraError names the camera and the refused setting
    spdlog::info("record: stereo camera {}{}{} -> {}", cc.left, cc.right.empty() ? "" : ",", cc.right, a.out);
  }
  wait_for_stop_signal(std::chrono::duration<double>(rc.duration_s), [&] { return writer.error().has_value(); });
  if (ldmrs) ldmrs->stop();
  if (camera) camera->stop();
  if (can_bus) can_bus->stop();
  if (can_log) can_log->close();
  writer.close();

  if (can_log) {
    const drivers::can::CanCounters c = can_bus->counters();
    std::printf("recorded %llu CAN frames to %s (%llu lost; %llu read errors, %llu bus error frames, %llu LD-MRS "
                "status frames)\n",
                static_cast<unsigned long long>(can_log->written()), can_log->file().c_str(),
                static_cast<unsigned long long>(can_log->lost()), static_cast<unsigned long long>(can_bus->read_errors()),
                static_cast<unsigned long long>(c.error_frames), static_cast<unsigned long long>(c.ldmrs_status_frames));
  }

  if (camera) {
    const drivers::gige::StereoDriverCounters s = camera->counters();
    std::printf("recorded %llu stereo pairs to %s (%llu skipped; frames %llu left, %llu right; dropped %llu incomplete, "
                "%llu unpaired; %llu packets missing; %llu cameras lost, %llu reopened)\n",
                static_cast<unsigned long long>(stereo_sink.written()), a.out.c_str(),
                static_cast<unsigned long long>(stereo_sink.skipped()), static_cast<unsigned long long>(s.frames_left),
                static_cast<unsigned long long>(s.frames_right), static_cast<unsigned long long>(s.dropped_incomplete),
                static_cast<unsigned long long>(s.dropped_unpaired), static_cast<unsigned long long>(s.missing_packets),
                static_cast<unsigned long long>(s.cameras_lost), static_cast<unsigned long long>(s.reopens));
  }
  if (ldmrs) {
    const auto c = ldmrs->counters();
    std::printf("recorded %llu LD-MRS scans to %s (%llu skipped; %llu reconnects, %llu bytes skipped, %llu malformed, "
                "%llu error messages)\n",
                static_cast<unsigned long long>(ldmrs_sink.written()), a.out.c_str(),
                static_cast<unsigned long long>(ldmrs_sink.skipped()), static_cast<unsigned long long>(c.reconnects),
                static_cast<unsigned long long>(c.bytes_skipped), static_cast<unsigned long long>(c.malformed),
                static_cast<unsigned long long>(c.error_messages));
  }
  if (auto e = writer.error()) {
    std::fprintf(stderr, "evigrid record: %s\n", e->c_str());
    return 1;
  }
  if (can_log && can_log->error()) {
    std::fprintf(stderr, "evigrid record: %s\n", can_log->error()->c_str());
    return 1;
  }
  if (camera && stereo_sink.written() == 0) {
    std::fprintf(stderr, "evigrid record: no stereo pair was recorded (do both cameras deliver frames?)\n");
    return 1;
  }
  return 0;
}

}  // namespace

void register_record(CLI::App& app, Context& ctx) {
  CLI::App* sub = app.add_subcommand("record", "writes live sensors as a RobotCar-format log");
  add_common_options(sub, ctx.common);
  auto args = std::make_shared<RecordArgs>();
  sub->add_option("--out", args->out, "log folder to write (created)")->required();
  sub->add_option("--ldmrs", args->ldmrs, "record the LD-MRS at HOST[:PORT] (overrides section ldmrs)");
  sub->add_option("--camera", args->camera,
                  "record the GigE Vision stereo camera LEFT,RIGHT (device ids, serials or addresses; overrides "
                  "camera.left/right). Sensors named on the command line are the ones recorded");
  sub->add_option("--can", args->can,
                  "record the SocketCAN interface IFACE to can/candump.log (overrides can.interface and record.can)");
  sub->add_option("--duration", args->duration_s, "stop after S seconds (0: until SIGINT/SIGTERM; overrides record.duration_s)")
      ->check(CLI::Range(0.0, 1e7));
  sub->callback([&ctx, args] {
    ctx.run = [args, &ctx](const config::Config& cfg) {
      args->manifest = output::manifest_of(ctx.argv, ctx.common.config_path, ctx.common.overrides);
      return run_record(cfg, *args);
    };
  });
}

}  // namespace evigrid::cli
