// Byte-aligned CAN signal decoding and encoding.
#include "drivers/can/signal.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace evigrid::drivers::can {

bool carries(const CanFrame& frame, const SignalSpec& spec) {
  return !frame.error && !frame.remote && frame.id == spec.id && frame.extended == spec.extended &&
         spec.start_byte >= 0 && spec.length_bytes >= 1 && spec.length_bytes <= 8 &&
         spec.start_byte + spec.length_bytes <= frame.len;
}

std::optional<std::int64_t> decode_raw(const CanFrame& frame, const SignalSpec& spec) {
  if (!carries(frame, spec)) return std::nullopt;
  std::uint64_t raw = 0;
  for (int i = 0; i < spec.length_bytes; ++i) {
    const int byte_index = spec.order == ByteOrder::kBigEndian ? spec.start_byte + i
                                                               : spec.start_byte + spec.length_bytes - 1 - i;
    raw = (raw << 8) | frame.data[static_cast<std::size_t>(byte_index)];
  }
  const int bits = spec.length_bytes * 8;
  if (spec.is_signed && bits < 64 && (raw & (std::uint64_t{1} << (bits - 1))) != 0) {
    raw |= ~((std::uint64_t{1} << bits) - 1);  // sign-extend
  }
  return static_cast<std::int64_t>(raw);
}

std::optional<double> decode_signal(const CanFrame& frame, const SignalSpec& spec) {
  const auto raw = decode_raw(frame, spec);
  if (!raw) return std::nullopt;
  const double v = spec.is_signed ? static_cast<double>(*raw)
                                  : static_cast<double>(static_cast<std::uint64_t>(*raw));
  return v * spec.scale + spec.offset;
}

bool encode_signal(CanFrame& frame, const SignalSpec& spec, double value) {
  const int bits = spec.length_bytes * 8;
  const double scaled = std::round((value - spec.offset) / spec.scale);
  if (std::isnan(scaled)) return false;  // (±inf saturates below; NaN would make the cast undefined)
  std::uint64_t raw = 0;
  if (spec.is_signed) {
    const double hi = bits >= 64 ? 9.2e18 : std::ldexp(1.0, bits - 1) - 1.0;
    const double lo = bits >= 64 ? -9.2e18 : -std::ldexp(1.0, bits - 1);
    raw = static_cast<std::uint64_t>(static_cast<std::int64_t>(std::clamp(scaled, lo, hi)));
  } else {
    const double hi = bits >= 64 ? 1.8e19 : std::ldexp(1.0, bits) - 1.0;
    raw = static_cast<std::uint64_t>(std::clamp(scaled, 0.0, hi));
  }
  frame.id = spec.id;
  frame.extended = spec.extended;
  frame.len = static_cast<std::uint8_t>(std::max<int>(frame.len, spec.start_byte + spec.length_bytes));
  for (int i = 0; i < spec.length_bytes; ++i) {
    const int shift = 8 * (spec.length_bytes - 1 - i);
    const int byte_index = spec.order == ByteOrder::kBigEndian ? spec.start_byte + i
                                                               : spec.start_byte + spec.length_bytes - 1 - i;
    frame.data[static_cast<std::size_t>(byte_index)] = static_cast<std::uint8_t>((raw >> shift) & 0xFFU);
  }
  return true;
}

}  // namespace evigrid::drivers::can
