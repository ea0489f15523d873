// Visual odometry (RobotCar vo/vo.csv) turned into the odometry messages the CAN driver produces:
// speed and yaw rate, so that a log with vo.csv feeds the pose track and the life-long layer the way
// CAN does on the vehicle.
//
// A vo.csv row (source_timestamp, destination_timestamp, x, y, z, roll, pitch, yaw) is the pose of
// the stereo frame at the source time expressed in the stereo frame at the destination time (the
// SDK chains abs(source) = abs(destination) · T(x, y, z, roll, pitch, yaw)); the source is the later
// frame. The stereo frame is the vehicle frame (x forward, y right, z down). With
// dt = source − destination, one row gives one Odometry stamped at the SOURCE time:
//   speed_mps      = sign(x) · √(x² + y²) / dt   (the horizontal chord travelled, forward positive)
//   yaw_rate_radps = −yaw / dt  when yaw_rate_left_positive (z down: positive yaw turns right),
//                    +yaw / dt  otherwise,
// i.e. the mean over (destination, source], reported when it is known, as a wheel-speed sensor
// reports the mean over its last period. z, roll and pitch are not used (planar odometry, as CAN).
// The chord differs from the arc by the factor sinc(yaw/2), below 1e-4 at 16 Hz in town.
// Rows with dt ≤ 0 or a non-finite value are skipped and counted.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "drivers/replay/robotcar_reader.hpp"
#include "evigrid/messages.hpp"

namespace evigrid::drivers::replay {

struct VoOdometry {
  std::vector<Odometry> odometry;  // stamps strictly increasing (the reader guarantees the sources do)
  std::uint64_t skipped = 0;       // rows with dt <= 0 or a non-finite value
  std::size_t first_skipped_line = 0;  // the vo.csv line of the first of them (VoRow::line)
};

/// The odometry of `rows` (the reader's vo()); seq numbers from 0. `yaw_rate_left_positive` must be
/// the convention the consumer reads odometry in (config poses.yaw_rate_left_positive).
VoOdometry odometry_from_vo(std::span<const VoRow> rows, bool yaw_rate_left_positive);

}  // namespace evigrid::drivers::replay
