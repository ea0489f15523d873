// The LD-MRS frames on CAN (ldmrs-protocol.md §11): errors/warnings on base+0xF (4 × UINT16 LE,
// repeated while active) and the vehicle-motion input frames 0x303–0x306 (big-endian: byte 0
// version = 2, bytes 1–2 INT16) that the scanner uses for its own ego-motion compensation.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "drivers/can/can_frame.hpp"
#include "drivers/can/signal.hpp"
#include "drivers/ldmrs/protocol.hpp"

namespace evigrid::drivers::can {

inline constexpr std::uint32_t kLdmrsDefaultBaseId = 0x500;
inline constexpr std::uint32_t kLdmrsErrorOffset = 0xF;
inline constexpr std::uint32_t kEgoVelocityId = 0x303;      // 0.01 m/s, forward positive
inline constexpr std::uint32_t kEgoLateralAccelId = 0x304;  // 0.001 m/s², left positive
inline constexpr std::uint32_t kEgoSteeringId = 0x305;      // 0.001 rad, left positive
inline constexpr std::uint32_t kEgoYawRateId = 0x306;       // 0.0001 rad/s
inline constexpr std::uint8_t kEgoMotionVersion = 2;

/// The four registers of an LD-MRS error/warning message: the same layout as Ethernet 0x2030.
using LdmrsStatusRegisters = ldmrs::ErrorWarning;
inline bool any_bit(const LdmrsStatusRegisters& r) { return (r.error1 | r.error2 | r.warning1 | r.warning2) != 0; }
/// The names of the set bits, e.g. "error1.apd_over_temperature, warning2.bit11".
std::string describe_ldmrs_status(const LdmrsStatusRegisters& r);

/// Decodes base+0xF; nullopt for another id or a frame shorter than 8 bytes.
std::optional<LdmrsStatusRegisters> decode_ldmrs_status(const CanFrame& frame,
                                                        std::uint32_t base_id = kLdmrsDefaultBaseId);

/// Ego motion as the scanner receives it.
struct EgoMotionInput {
  std::optional<double> velocity_mps;
  std::optional<double> lateral_accel_mps2;
  std::optional<double> steering_wheel_rad;
  std::optional<double> yaw_rate_radps;
};

/// True when `spec` reads a value where the LD-MRS ego-motion input frames hold it: a standard
/// id in 0x303–0x306, a 2-byte field from byte 1 (byte 0 is then the frame's version).
inline bool is_ego_motion_layout(const SignalSpec& spec) {
  return !spec.extended && spec.id >= kEgoVelocityId && spec.id <= kEgoYawRateId && spec.start_byte == 1 &&
         spec.length_bytes == 2;
}

/// Decodes one of 0x303–0x306 into `out`; false for any other frame or a wrong version byte.
bool decode_ego_motion(const CanFrame& frame, EgoMotionInput& out);

/// Builds the 0x303 (velocity) and 0x306 (yaw rate) frames for the scanner: DLC 8, zero padded
/// (the reply frames of the CAN protocol are DLC 8 too; the sources give no DLC for the inputs).
CanFrame encode_ego_velocity(double velocity_mps);
CanFrame encode_ego_yaw_rate(double yaw_rate_radps);

}  // namespace evigrid::drivers::can
