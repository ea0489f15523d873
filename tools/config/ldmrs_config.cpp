// Config sections `ldmrs` (the LD-MRS Ethernet driver) and `record` (`evigrid record`).
#include <string>

#include "drivers/ldmrs/client.hpp"
#include "tools/config/sections.hpp"

namespace evigrid::config {

void read_ldmrs(ConfigNode node, drivers::ldmrs::LdmrsConfig& c) {
  node.get("host", c.host);
  if (c.host.empty()) node.fail("host", "must be an IPv4 address or a host name");
  int port = c.port;
  node.get("port", port, 1, 65535);
  c.port = static_cast<std::uint16_t>(port);
  node.get("scan_frequency_hz", c.scan_frequency_hz);
  if (drivers::ldmrs::frequency_param(c.scan_frequency_hz) == 0) {
    node.fail("scan_frequency_hz", "must be 12.5, 25 or 50 (got " + std::to_string(c.scan_frequency_hz) + ")");
  }
  node.get("start_angle_deg", c.start_angle_deg, -59.9, 50.0);
  node.get("end_angle_deg", c.end_angle_deg, -60.0, 49.9);
  if (drivers::ldmrs::start_angle_ticks(c.start_angle_deg) <= drivers::ldmrs::end_angle_ticks(c.end_angle_deg)) {
    node.fail("end_angle_deg", "must be below start_angle_deg (the scanner sweeps from start down to end)");
  }
  node.get("error_output", c.error_output);
  node.get("sync_clock", c.sync_clock);
  node.get("read_beam_tilt", c.read_beam_tilt);
  node.get("connect_timeout_s", c.connect_timeout_s, 0.01, 60.0);
  node.get("reply_timeout_s", c.reply_timeout_s, 0.01, 60.0);
  node.get("data_timeout_s", c.data_timeout_s, 0.0, 3600.0);
  node.get("backoff_initial_s", c.backoff_initial_s, 0.001, 60.0);
  node.get("backoff_max_s", c.backoff_max_s, 0.001, 600.0);
  if (c.backoff_max_s < c.backoff_initial_s) node.fail("backoff_max_s", "must be at least backoff_initial_s");
  node.get("time_window_scans", c.time_window_scans, 1, 10000);
  node.get("clock_jump_s", c.clock_jump_s, 0.001, 3600.0);
  ConfigNode m = node.child("mounting");
  m.get("enabled", c.mounting.enabled);
  m.get("x_m", c.mounting.x_m, -100.0, 100.0);
  m.get("y_m", c.mounting.y_m, -100.0, 100.0);
  m.get("z_m", c.mounting.z_m, -100.0, 100.0);
  m.get("roll_rad", c.mounting.roll_rad, -7.0, 7.0);
  m.get("pitch_rad", c.mounting.pitch_rad, -7.0, 7.0);
  m.get("yaw_rad", c.mounting.yaw_rad, -7.0, 7.0);
  m.finish();
  node.finish();
}

void read_record(ConfigNode node, record::RecordConfig& c) {
  node.get("duration_s", c.duration_s, 0.0, 1e7);
  node.get("ldmrs", c.ldmrs);
  node.get("can", c.can);
  node.finish();
}

}  // namespace evigrid::config
