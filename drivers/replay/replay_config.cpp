// Config section `replay` to reader and driver options.
#include "drivers/replay/replay_config.hpp"

namespace evigrid::drivers::replay {

RobotcarLog::Options log_options(const ReplayConfig& c) {
  RobotcarLog::Options o;
  o.calibration_dir = c.calibration_dir;
  o.stereo_format = c.stereo_format;
  o.ins_gap_warn = seconds_to_micros(c.ins_gap_warn_s);
  return o;
}

ReplayOptions replay_options(const ReplayConfig& c, const RobotcarLog& log) {
  ReplayOptions o;
  o.paced = c.realtime;
  o.speed = c.speed;
  o.odometry_from_vo = c.odometry_from_vo;
  if (const std::optional<Timestamp> first = log.first_stamp()) {
    if (c.start_s > 0.0) o.start = *first + seconds_to_micros(c.start_s);
    if (c.end_s > 0.0) o.end = *first + seconds_to_micros(c.end_s);
  }
  return o;
}

}  // namespace evigrid::drivers::replay
