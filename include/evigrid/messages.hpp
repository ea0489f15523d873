// Sensor messages: value types stamped with one clock. What crosses a thread lives in a slot of a
// pool allocated at start-up (pipeline/), so the variable-size parts (points, pixels) are
// containers whose capacity the pool reserves once; a driver fills them within that capacity.
#pragma once

#include <cstdint>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "evigrid/time.hpp"

namespace evigrid {

/// Point flags as on the LD-MRS wire (ldmrs-protocol.md §6.4).
enum LaserPointFlags : std::uint8_t {
  kPointTransparent = 0x01,
  kPointClutter = 0x02,
  kPointGround = 0x04,
  kPointDirt = 0x08,
};

/// One echo, Cartesian in the scanner frame as RobotCar stores it: x forward, y right, z down [m].
/// (The LD-MRS wire frame is DIN 70000, y left, z up: the live driver flips y and z.)
struct LaserPoint {
  float x_m = 0.0F;
  float y_m = 0.0F;
  float z_m = 0.0F;
  float echo_width_m = 0.0F;  // 0 when unknown (RobotCar logs)
  std::int8_t layer = -1;     // 0 (lowest) … 3; -1 unknown, derive it from the elevation
  std::uint8_t echo = 0;      // 0 … 2
  std::uint8_t flags = 0;     // LaserPointFlags
  std::uint8_t reserved = 0;
};

struct LaserScan {
  Timestamp stamp;          // host time of the scan (mid-scan when known)
  Timestamp start;          // first measurement (sensor time mapped to host time)
  Timestamp end;            // last measurement
  std::uint64_t seq = 0;    // per-stream sequence number, from the driver
  std::uint32_t scan_number = 0;  // as the scanner counts (wraps at 2^16 on the wire)
  std::uint16_t scanner_status = 0;
  std::uint16_t scan_flags = 0;   // bit 10: mirror side
  std::vector<LaserPoint> points;  // capacity reserved by the pool
};

enum class PixelFormat : std::uint8_t {
  kMono8,
  kBayerGB8,  // RobotCar: row 0 = G B
  kBayerGR8,
  kBayerRG8,
  kBayerBG8,
};

/// A synchronised stereo pair. The images are 8-bit single channel (mono or raw Bayer) and live in
/// buffers allocated with the slot; a driver writes pixels straight into them.
struct StereoPair {
  Timestamp stamp;        // capture time of the pair (left camera)
  std::uint64_t seq = 0;
  PixelFormat format = PixelFormat::kMono8;
  std::int64_t exposure_us = 0;   // 0 when unknown
  std::int64_t pair_skew_us = 0;  // right minus left device time, 0 when unknown
  cv::Mat left;   // CV_8UC1
  cv::Mat right;  // CV_8UC1
};

/// Vehicle motion from CAN or another odometry source.
struct Odometry {
  Timestamp stamp;
  std::uint64_t seq = 0;
  double speed_mps = 0.0;      // forward positive [m/s]
  double yaw_rate_radps = 0.0;  // [rad/s]; sign as in the source, documented by the source
};

/// One INS solution row (RobotCar gps/ins.csv): NED on the UTM grid.
struct InsPose {
  Timestamp stamp;
  std::uint64_t seq = 0;
  double northing_m = 0.0;
  double easting_m = 0.0;
  double down_m = 0.0;
  double roll_rad = 0.0;
  double pitch_rad = 0.0;
  double yaw_rad = 0.0;
  double vel_north_mps = 0.0;
  double vel_east_mps = 0.0;
  double vel_down_mps = 0.0;
  bool solution_good = true;  // ins_status == INS_SOLUTION_GOOD
};

}  // namespace evigrid
