// Settings of the LD-MRS Ethernet driver (config section `ldmrs`, read by
// tools/config/ldmrs_config.cpp). Defaults are the sensor's (ldmrs-protocol.md §2, §10.4).
#pragma once

#include <cstdint>
#include <string>

namespace evigrid::drivers::ldmrs {

/// Scanner mounting pose used to transform points out of the scanner frame (RobotCar convention:
/// x forward, y right, z down; R = Rz(yaw)·Ry(pitch)·Rx(roll)) [m, rad].
struct MountingConfig {
  bool enabled = false;  // false: points stay in the scanner frame
  double x_m = 0.0;
  double y_m = 0.0;
  double z_m = 0.0;
  double roll_rad = 0.0;
  double pitch_rad = 0.0;
  double yaw_rad = 0.0;
};

struct LdmrsConfig {
  std::string host = "192.168.0.1";  // the sensor's default address
  std::uint16_t port = 12002;
  double scan_frequency_hz = 12.5;  // 12.5, 25 or 50
  double start_angle_deg = 50.0;    // first (leftmost) angle, ≤ +50; greater than end_angle_deg
  double end_angle_deg = -60.0;     // last angle, ≥ −60
  bool error_output = true;         // ask for errors/warnings (0x2030) besides scans
  bool sync_clock = true;           // set the sensor's NTP clock to host time at start-up
  bool read_beam_tilt = true;       // read 0x3302 (beam tilt) and 0x1109 (upside down) at start-up
  double connect_timeout_s = 2.0;
  double reply_timeout_s = 2.0;     // per command (libsick waits 2 s)
  double data_timeout_s = 2.0;      // no scan for this long while measuring: reconnect
  double backoff_initial_s = 0.1;   // first wait after a failed or dropped connection
  double backoff_max_s = 5.0;       // doubling stops here
  int time_window_scans = 50;       // window of the min-filtered clock offset (time_mapper.hpp)
  double clock_jump_s = 0.5;        // offset change that counts as a clock jump
  MountingConfig mounting;
};

}  // namespace evigrid::drivers::ldmrs
