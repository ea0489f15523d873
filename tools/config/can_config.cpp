// Config section `can`: the CAN interface, odometry signals, LD-MRS frames on CAN.
#include "tools/config/sections.hpp"

namespace evigrid::config {

namespace {
void read_signal(ConfigNode node, drivers::can::SignalSpec& s) {
  using drivers::can::ByteOrder;
  std::uint32_t id = s.id;
  node.get("id", id, std::uint32_t{0}, std::uint32_t{0x1FFFFFFF});
  node.get("extended", s.extended);
  if (!s.extended && id > 0x7FF) node.fail("id", "a standard (11-bit) identifier must be at most 0x7FF");
  s.id = id;
  node.get("start_byte", s.start_byte, 0, 63);
  node.get("length_bytes", s.length_bytes, 1, 8);
  if (s.start_byte + s.length_bytes > 64) node.fail("length_bytes", "field runs past the end of a frame");
  std::string order = s.order == ByteOrder::kBigEndian ? "big" : "little";
  node.get_choice("byte_order", order, {"big", "little"});
  s.order = order == "big" ? ByteOrder::kBigEndian : ByteOrder::kLittleEndian;
  node.get("signed", s.is_signed);
  node.get("scale", s.scale);
  if (!(s.scale != 0.0) || !std::isfinite(s.scale)) node.fail("scale", "must be a finite non-zero number");
  node.get("offset", s.offset);
  if (!std::isfinite(s.offset)) node.fail("offset", "must be a finite number");
  node.finish();
}
}  // namespace

void read_can(ConfigNode node, drivers::can::CanConfig& c) {
  node.get("interface", c.interface);
  if (c.interface.empty() || c.interface.size() >= 16) node.fail("interface", "must be a network interface name (1–15 characters)");
  node.get("decode_ldmrs", c.decode_ldmrs);
  node.get("ldmrs_base_id", c.ldmrs_base_id, std::uint32_t{0}, std::uint32_t{0x7F0});
  node.get("send_ego_motion", c.send_ego_motion);
  node.get("ego_motion_min_interval_s", c.ego_motion_min_interval_s, 0.0, 10.0);
  ConfigNode odo = node.child("odometry");
  odo.get("enabled", c.odometry.enabled);
  odo.get("use_yaw_rate", c.odometry.use_yaw_rate);
  read_signal(odo.child("speed"), c.odometry.speed);
  read_signal(odo.child("yaw_rate"), c.odometry.yaw_rate);
  odo.finish();
  node.finish();
}

}  // namespace evigrid::config
