// libFuzzer target for the LD-MRS stream decoder and every payload decoder (drivers/ldmrs/protocol).
// The input is split into chunks whose sizes come from the input itself, pushed through
// StreamDecoder, and each frame is decoded by type. Invariants checked (a violation traps):
//  * every byte pushed is either in a delivered frame, skipped, or still buffered;
//  * a delivered frame's payload has its header's size and that size is plausible for its type;
//  * a delivered scan decodes, and re-encoding it gives the same payload bytes (lossless round trip);
//  * error/warning, reply, status and parameter payloads decode without reading out of bounds.
// Built only with EVIGRID_FUZZ=ON (clang, -fsanitize=fuzzer,address,undefined); run by tools/fuzz.sh.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

#include "drivers/ldmrs/protocol.hpp"

namespace ld = evigrid::drivers::ldmrs;

namespace {

void check(bool ok) {
  if (!ok) __builtin_trap();
}

void decode_frame(const ld::Frame& f, std::vector<std::uint8_t>& scratch) {
  check(f.payload.size() == f.header.size);
  check(ld::plausible_size(f.header.data_type, f.header.size));
  switch (f.header.data_type) {
    case ld::data_type::kScan: {
      const auto v = ld::decode_scan(f.payload);
      check(v.has_value());
      float sum = 0.0F;
      std::vector<ld::WirePoint> pts(v->size());
      for (std::size_t i = 0; i < v->size(); ++i) {
        pts[i] = v->point(i);
        ld::ConversionParams cp;
        cp.beam_tilt_rad = 0.001 * static_cast<double>(pts[i].flags);
        const evigrid::LaserPoint p = ld::to_laser_point(pts[i], v->header.scan_flags, v->header.ticks_per_rotation, cp);
        sum += p.x_m;
      }
      (void)sum;
      scratch.clear();
      ld::encode_scan(v->header, pts, f.header.time, scratch);
      check(scratch.size() == ld::kHeaderSize + f.payload.size());
      check(std::memcmp(scratch.data() + ld::kHeaderSize, f.payload.data(), f.payload.size()) == 0);
      (void)ld::to_timestamp(v->header.start_time);
      break;
    }
    case ld::data_type::kErrorWarning: {
      const auto ew = ld::decode_error_warning(f.payload);
      check(ew.has_value());
      for (int b = 0; b < ld::kErrorWarningBits; ++b) {
        if ((ew->reg(b / 16) >> (b % 16)) & 1U) (void)ld::error_warning_bit_name(b);
      }
      break;
    }
    case ld::data_type::kReply: {
      const auto r = ld::decode_reply(f.payload);
      check(r.has_value());
      if (const auto s = ld::decode_status_reply(r->data)) (void)s->temperature_c();
      (void)ld::decode_parameter_reply(r->data);
      break;
    }
    case ld::data_type::kCommand:
      (void)ld::decode_command(f.payload);
      break;
    default:
      break;
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  // First byte: chunk size pattern (1..256 bytes per push).
  const std::size_t chunk = static_cast<std::size_t>(data[0]) + 1;
  data += 1;
  size -= 1;
  ld::StreamDecoder d(64);
  std::vector<std::uint8_t> scratch;
  std::size_t pushed = 0;
  std::size_t framed = 0;
  ld::Frame f;
  for (std::size_t at = 0; at < size; at += chunk) {
    const std::size_t n = std::min(chunk, size - at);
    d.push(ld::Bytes(data + at, n));
    pushed += n;
    while (d.next(f)) {
      framed += ld::kHeaderSize + f.payload.size();
      decode_frame(f, scratch);
    }
    check(pushed == framed + d.bytes_skipped() + d.buffered());
  }
  return 0;
}
