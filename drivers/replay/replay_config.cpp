// Config section `replay` to reader and driver options.
#include "drivers/replay/replay_config.hpp"

#include <filesystem>
#include <stdexcept>
#include <utility>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "drivers/can/candump_log.hpp"

namespace evigrid::drivers::replay {

RobotcarLog::Options log_options(const ReplayConfig& c) {
  RobotcarLog::Options o;
  o.calibration_dir = c.calibration_dir;
  o.stereo_format = c.stereo_format;
  o.ins_gap_warn = seconds_to_micros(c.ins_gap_warn_s);
  return o;
}

ReplayOptions replay_options(const ReplayConfig& c, const RobotcarLog& log, const can::CanConfig* can) {
  // The config reader refuses this with file and line; flags (--start/--end) bypass it.
  if (c.end_s > 0.0 && c.end_s <= c.start_s) {
    throw std::invalid_argument(fmt::format("replay window: the end ({} s, --end or replay.end_s) must be after the "
                                            "start ({} s, --start or replay.start_s), or 0 for the log's end",
                                            c.end_s, c.start_s));
  }
  ReplayOptions o;
  o.paced = c.realtime;
  o.speed = c.speed;
  o.odometry_from_vo = c.odometry_from_vo;
  if (const std::optional<Timestamp> first = log.first_stamp()) {
    if (c.start_s > 0.0) o.start = *first + seconds_to_micros(c.start_s);
    if (c.end_s > 0.0) o.end = *first + seconds_to_micros(c.end_s);
  }
  const std::filesystem::path candump = log.folder() / can::kLogCandumpFile;
  if (can != nullptr && c.odometry_from_can && std::filesystem::exists(candump)) {
    can::CandumpOdometry d = can::odometry_from_candump(candump, *can);
    spdlog::info("{}: {} CAN frames ({} malformed, skipped) -> {} odometry samples, replayed instead of vo/vo.csv",
                 candump.string(), d.stats.frames, d.stats.malformed, d.odometry.size());
    if (d.odometry.empty()) {
      spdlog::warn("{}: no odometry decoded: do can.odometry's signal ids match the recorded bus?", candump.string());
    }
    o.can_odometry = std::move(d.odometry);
  }
  return o;
}

}  // namespace evigrid::drivers::replay
