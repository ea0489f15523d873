// What the CAN drivers are told: the interface, how vehicle speed and yaw rate are encoded on the
// vehicle's bus, and what to do with the LD-MRS frames.
#pragma once

#include <cstdint>
#include <string>

#include "drivers/can/ldmrs_can.hpp"
#include "drivers/can/signal.hpp"

namespace evigrid::drivers::can {

struct OdometrySignals {
  bool enabled = true;
  /// By default the LD-MRS ego-motion input frames (0x303 velocity, 0x306 yaw rate), which a
  /// vehicle gateway sends for the scanner; describe the vehicle's own frames in config otherwise.
  SignalSpec speed{kEgoVelocityId, false, 1, 2, ByteOrder::kBigEndian, true, 0.01, 0.0};
  SignalSpec yaw_rate{kEgoYawRateId, false, 1, 2, ByteOrder::kBigEndian, true, 0.0001, 0.0};
  bool use_yaw_rate = true;  // false: odometry carries speed only (yaw rate 0)
};

struct CanConfig {
  std::string interface = "can0";
  OdometrySignals odometry;
  bool decode_ldmrs = true;                          // count and log LD-MRS error/warning frames
  std::uint32_t ldmrs_base_id = kLdmrsDefaultBaseId;  // parameter 0x1010 of the scanner
  bool send_ego_motion = false;                      // forward decoded odometry as 0x303/0x306
  double ego_motion_min_interval_s = 0.02;           // at most 50 Hz of ego-motion frames
};

}  // namespace evigrid::drivers::can
