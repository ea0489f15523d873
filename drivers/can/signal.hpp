// Decoding a scalar signal from a CAN frame as described in config: identifier, start byte,
// length in bytes, byte order, signedness, scale and offset (value = raw·scale + offset).
#pragma once

#include <cstdint>
#include <optional>

#include "drivers/can/can_frame.hpp"

namespace evigrid::drivers::can {

enum class ByteOrder : std::uint8_t {
  kBigEndian,     // Motorola: most significant byte first
  kLittleEndian,  // Intel: least significant byte first
};

struct SignalSpec {
  std::uint32_t id = 0;
  bool extended = false;
  int start_byte = 0;    // first byte of the field, 0-based
  int length_bytes = 2;  // 1 … 8
  ByteOrder order = ByteOrder::kBigEndian;
  bool is_signed = true;
  double scale = 1.0;
  double offset = 0.0;
};

/// True when the frame carries this signal (same id and kind) and is long enough for it.
bool carries(const CanFrame& frame, const SignalSpec& spec);
/// The raw integer of the field (sign-extended when signed); nullopt if the frame does not carry it.
std::optional<std::int64_t> decode_raw(const CanFrame& frame, const SignalSpec& spec);
/// The physical value raw·scale + offset; nullopt if the frame does not carry the signal.
std::optional<double> decode_signal(const CanFrame& frame, const SignalSpec& spec);
/// Writes value into the frame's field (rounding (value − offset)/scale, saturating to the range).
/// false (and the frame left as it was) for a value that is not finite: NaN has no raw value.
bool encode_signal(CanFrame& frame, const SignalSpec& spec, double value);

}  // namespace evigrid::drivers::can
