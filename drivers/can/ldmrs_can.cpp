// LD-MRS CAN frames: status registers and ego-motion input.
#include "drivers/can/ldmrs_can.hpp"

#include "drivers/can/signal.hpp"

namespace evigrid::drivers::can {

namespace {
std::uint16_t le16(const CanFrame& f, int at) {
  return static_cast<std::uint16_t>(f.data[static_cast<std::size_t>(at)] |
                                    (f.data[static_cast<std::size_t>(at + 1)] << 8));
}
SignalSpec ego_field(std::uint32_t id, double scale) {
  return SignalSpec{id, false, 1, 2, ByteOrder::kBigEndian, true, scale, 0.0};
}
CanFrame ego_frame(std::uint32_t id, double scale, double value) {
  CanFrame f;
  f.len = 8;
  f.data[0] = kEgoMotionVersion;
  encode_signal(f, ego_field(id, scale), value);
  return f;
}
}  // namespace

std::string describe_ldmrs_status(const LdmrsStatusRegisters& r) {
  std::string out;
  for (int bit = 0; bit < ldmrs::kErrorWarningBits; ++bit) {
    if ((r.reg(bit / 16) >> (bit % 16)) & 1U) {
      if (!out.empty()) out += ", ";
      out += ldmrs::error_warning_bit_name(bit);
    }
  }
  return out.empty() ? "no bits set" : out;
}

std::optional<LdmrsStatusRegisters> decode_ldmrs_status(const CanFrame& frame, std::uint32_t base_id) {
  if (frame.error || frame.remote || frame.extended || frame.id != base_id + kLdmrsErrorOffset ||
      frame.len < 8) {
    return std::nullopt;
  }
  return LdmrsStatusRegisters{le16(frame, 0), le16(frame, 2), le16(frame, 4), le16(frame, 6)};
}

bool decode_ego_motion(const CanFrame& frame, EgoMotionInput& out) {
  if (frame.extended || frame.len < 3 || frame.data[0] != kEgoMotionVersion) return false;
  switch (frame.id) {
    case kEgoVelocityId: out.velocity_mps = decode_signal(frame, ego_field(frame.id, 0.01)); return true;
    case kEgoLateralAccelId: out.lateral_accel_mps2 = decode_signal(frame, ego_field(frame.id, 0.001)); return true;
    case kEgoSteeringId: out.steering_wheel_rad = decode_signal(frame, ego_field(frame.id, 0.001)); return true;
    case kEgoYawRateId: out.yaw_rate_radps = decode_signal(frame, ego_field(frame.id, 0.0001)); return true;
    default: return false;
  }
}

CanFrame encode_ego_velocity(double velocity_mps) { return ego_frame(kEgoVelocityId, 0.01, velocity_mps); }
CanFrame encode_ego_yaw_rate(double yaw_rate_radps) { return ego_frame(kEgoYawRateId, 0.0001, yaw_rate_radps); }

}  // namespace evigrid::drivers::can
