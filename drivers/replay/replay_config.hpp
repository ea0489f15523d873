// Config section `replay`: how `evigrid replay` reads and paces a RobotCar log. Read by
// tools/config/replay_config.cpp; turned into RobotcarLog::Options and ReplayOptions by
// log_options() / replay_options() below. Command-line flags (--realtime, --speed, --start, --end)
// override it.
#pragma once

#include <string>

#include "drivers/can/can_config.hpp"
#include "drivers/replay/replay_driver.hpp"
#include "drivers/replay/robotcar_reader.hpp"
#include "evigrid/messages.hpp"

namespace evigrid::drivers::replay {

struct ReplayConfig {
  std::string calibration_dir;  // extrinsics/ and models/ folder; empty: the log folder itself
  bool realtime = false;        // pace by the recorded timestamps (× speed) instead of unpaced
  double speed = 1.0;           // realtime: recorded seconds per wall second (> 0)
  double start_s = 0.0;         // window start, seconds after the log's first stamp
  double end_s = 0.0;           // window end, seconds after the log's first stamp; 0: the end
  PixelFormat stereo_format = PixelFormat::kBayerGB8;  // what the stereo PNGs hold
  double ins_gap_warn_s = 0.1;  // INS rows further apart are reported as a gap
  bool odometry_from_vo = true; // vo/vo.csv (when present) replayed as odometry (vo_odometry.hpp)
  bool odometry_from_can = true; // can/candump.log (when present) replayed as odometry instead of vo.csv
};

/// The reader options the section gives.
RobotcarLog::Options log_options(const ReplayConfig& c);
/// The driver options the section gives, the window placed relative to log.first_stamp() (an end_s
/// not after start_s throws std::invalid_argument naming both keys and flags). With
/// `can` (the config's `can` section) and odometry_from_can, a can/candump.log in the log folder is
/// decoded with its signals into ReplayOptions::can_odometry (malformed lines counted and logged
/// with file:line; a file that cannot be read throws naming it).
ReplayOptions replay_options(const ReplayConfig& c, const RobotcarLog& log, const can::CanConfig* can = nullptr);

}  // namespace evigrid::drivers::replay
