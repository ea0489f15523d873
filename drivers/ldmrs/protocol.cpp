// LD-MRS protocol encode/decode (see protocol.hpp; ldmrs-protocol.md). Header fields are big-endian,
// every payload little-endian (§5).
#include "drivers/ldmrs/protocol.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>

#include "evigrid/ldmrs_geometry.hpp"

namespace evigrid::drivers::ldmrs {

namespace {

std::uint16_t be16(const std::uint8_t* p) { return static_cast<std::uint16_t>((p[0] << 8) | p[1]); }
std::uint32_t be32(const std::uint8_t* p) {
  return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) | p[3];
}
std::uint16_t le16(const std::uint8_t* p) { return static_cast<std::uint16_t>(p[0] | (p[1] << 8)); }
std::int16_t le16s(const std::uint8_t* p) { return static_cast<std::int16_t>(le16(p)); }
std::uint32_t le32(const std::uint8_t* p) {
  return std::uint32_t{p[0]} | (std::uint32_t{p[1]} << 8) | (std::uint32_t{p[2]} << 16) | (std::uint32_t{p[3]} << 24);
}
void put_be16(std::uint8_t* p, std::uint16_t v) {
  p[0] = static_cast<std::uint8_t>(v >> 8);
  p[1] = static_cast<std::uint8_t>(v);
}
void put_be32(std::uint8_t* p, std::uint32_t v) {
  put_be16(p, static_cast<std::uint16_t>(v >> 16));
  put_be16(p + 2, static_cast<std::uint16_t>(v));
}
void put_le16(std::uint8_t* p, std::uint16_t v) {
  p[0] = static_cast<std::uint8_t>(v);
  p[1] = static_cast<std::uint8_t>(v >> 8);
}
void put_le16s(std::uint8_t* p, std::int16_t v) { put_le16(p, static_cast<std::uint16_t>(v)); }
void put_le32(std::uint8_t* p, std::uint32_t v) {
  put_le16(p, static_cast<std::uint16_t>(v));
  put_le16(p + 2, static_cast<std::uint16_t>(v >> 16));
}

CommandMessage make_command(std::uint16_t id, std::size_t payload_size, std::uint16_t index,
                            std::uint32_t value, bool has_index, bool has_value) {
  CommandMessage m;
  m.id = id;
  m.size = kHeaderSize + payload_size;
  MessageHeader h;
  h.size = static_cast<std::uint32_t>(payload_size);
  h.data_type = data_type::kCommand;
  write_header(m.bytes.data(), h);
  std::uint8_t* p = m.bytes.data() + kHeaderSize;
  put_le16(p, id);
  put_le16(p + 2, 0);  // reserved: 0 as documented (§13.19)
  if (has_index) put_le16(p + 4, index);
  if (has_value) put_le32(p + 6, value);
  return m;
}

void append_message(std::uint16_t type, Bytes payload, Ntp64 time, std::vector<std::uint8_t>& out) {
  const std::size_t at = out.size();
  out.resize(at + kHeaderSize + payload.size());
  MessageHeader h;
  h.size = static_cast<std::uint32_t>(payload.size());
  h.data_type = type;
  h.time = time;
  write_header(out.data() + at, h);
  if (!payload.empty()) std::memcpy(out.data() + at + kHeaderSize, payload.data(), payload.size());
}

}  // namespace

// --- NTP64 ----------------------------------------------------------------------------------------

Timestamp to_timestamp(Ntp64 t) {
  const std::int64_t unix_s = static_cast<std::int64_t>(t.seconds) - std::int64_t{kNtpUnixOffsetS};
  // fraction · 1e6 / 2^32, rounded.
  const std::int64_t us = static_cast<std::int64_t>((std::uint64_t{t.fraction} * 1000000ULL + (1ULL << 31)) >> 32);
  return from_micros(unix_s * 1000000 + us);
}

Ntp64 to_ntp(Timestamp t) {
  const std::int64_t us = to_micros(t);
  std::int64_t s = us / 1000000;
  std::int64_t rem = us % 1000000;
  if (rem < 0) {
    rem += 1000000;
    --s;
  }
  Ntp64 n;
  n.seconds = static_cast<std::uint32_t>(s + std::int64_t{kNtpUnixOffsetS});
  n.fraction = static_cast<std::uint32_t>(((static_cast<std::uint64_t>(rem) << 32) + 500000ULL) / 1000000ULL);
  return n;
}

Ntp64 read_ntp_header(const std::uint8_t* p) { return Ntp64{be32(p), be32(p + 4)}; }
void write_ntp_header(std::uint8_t* p, Ntp64 t) {
  put_be32(p, t.seconds);
  put_be32(p + 4, t.fraction);
}
Ntp64 read_ntp_payload(const std::uint8_t* p) { return Ntp64{le32(p + 4), le32(p)}; }
void write_ntp_payload(std::uint8_t* p, Ntp64 t) {
  put_le32(p, t.fraction);
  put_le32(p + 4, t.seconds);
}

// --- header ---------------------------------------------------------------------------------------

void write_header(std::uint8_t* p, const MessageHeader& h) {
  put_be32(p, kMagicWord);
  put_be32(p + 4, h.previous_size);
  put_be32(p + 8, h.size);
  p[12] = 0;
  p[13] = h.device_id;
  put_be16(p + 14, h.data_type);
  write_ntp_header(p + 16, h.time);
}

std::optional<MessageHeader> read_header(Bytes bytes) {
  if (bytes.size() < kHeaderSize || be32(bytes.data()) != kMagicWord) return std::nullopt;
  const std::uint8_t* p = bytes.data();
  MessageHeader h;
  h.previous_size = be32(p + 4);
  h.size = be32(p + 8);
  h.device_id = p[13];
  h.data_type = be16(p + 14);
  h.time = read_ntp_header(p + 16);
  return h;
}

bool plausible_size(std::uint16_t type, std::uint32_t size) {
  switch (type) {
    case data_type::kErrorWarning:
      return size == kErrorWarningSize;
    case data_type::kScan:
      return size >= kScanHeaderSize && size <= kMaxPayloadSize && (size - kScanHeaderSize) % kScanPointSize == 0;
    case data_type::kCommand:
      return size >= 4 && size <= kMaxCommandPayloadSize;
    case data_type::kReply:
      return size >= 2 && size <= kMaxCommandPayloadSize;
    default:
      return size <= kMaxPayloadSize;
  }
}

bool scan_size_matches(std::uint32_t size, Bytes first) {
  if (first.size() < kScanHeaderSize) return false;
  const std::uint32_t n = le16(first.data() + 28);
  return size == kScanHeaderSize + kScanPointSize * n;
}

// --- scans ----------------------------------------------------------------------------------------

WirePoint read_point(const std::uint8_t* p) {
  WirePoint w;
  w.layer = static_cast<std::uint8_t>(p[0] & 0x0F);
  w.echo = static_cast<std::uint8_t>(p[0] >> 4);  // shifted down (§13.6)
  w.flags = p[1];
  w.angle_ticks = le16s(p + 2);
  w.distance_cm = le16(p + 4);
  w.echo_width_cm = le16(p + 6);
  w.reserved = le16(p + 8);
  return w;
}

void write_point(std::uint8_t* p, const WirePoint& w) {
  p[0] = static_cast<std::uint8_t>((w.layer & 0x0F) | ((w.echo & 0x0F) << 4));
  p[1] = w.flags;
  put_le16s(p + 2, w.angle_ticks);
  put_le16(p + 4, w.distance_cm);
  put_le16(p + 6, w.echo_width_cm);
  put_le16(p + 8, w.reserved);
}

WirePoint ScanView::point(std::size_t i) const { return read_point(point_bytes.data() + i * kScanPointSize); }

std::optional<ScanView> decode_scan(Bytes payload) {
  if (payload.size() < kScanHeaderSize) return std::nullopt;
  const std::uint8_t* p = payload.data();
  ScanView v;
  ScanHeader& h = v.header;
  h.scan_number = le16(p + 0);
  h.scanner_status = le16(p + 2);
  h.sync_phase_offset = le16(p + 4);
  h.start_time = read_ntp_payload(p + 6);
  h.end_time = read_ntp_payload(p + 14);
  h.ticks_per_rotation = le16(p + 22);
  h.start_angle_ticks = le16s(p + 24);
  h.end_angle_ticks = le16s(p + 26);
  h.point_count = le16(p + 28);
  h.mounting_yaw_ticks = le16s(p + 30);
  h.mounting_pitch_ticks = le16s(p + 32);
  h.mounting_roll_ticks = le16s(p + 34);
  h.mounting_x_cm = le16s(p + 36);
  h.mounting_y_cm = le16s(p + 38);
  h.mounting_z_cm = le16s(p + 40);
  h.scan_flags = le16(p + 42);
  if (payload.size() != kScanHeaderSize + kScanPointSize * std::size_t{h.point_count}) return std::nullopt;
  v.point_bytes = payload.subspan(kScanHeaderSize);
  return v;
}

void encode_scan(const ScanHeader& header, std::span<const WirePoint> points, Ntp64 message_time,
                 std::vector<std::uint8_t>& out) {
  const std::size_t payload = kScanHeaderSize + kScanPointSize * points.size();
  const std::size_t at = out.size();
  out.resize(at + kHeaderSize + payload);
  MessageHeader mh;
  mh.size = static_cast<std::uint32_t>(payload);
  mh.data_type = data_type::kScan;
  mh.time = message_time;
  write_header(out.data() + at, mh);
  std::uint8_t* p = out.data() + at + kHeaderSize;
  put_le16(p + 0, header.scan_number);
  put_le16(p + 2, header.scanner_status);
  put_le16(p + 4, header.sync_phase_offset);
  write_ntp_payload(p + 6, header.start_time);
  write_ntp_payload(p + 14, header.end_time);
  put_le16(p + 22, header.ticks_per_rotation);
  put_le16s(p + 24, header.start_angle_ticks);
  put_le16s(p + 26, header.end_angle_ticks);
  put_le16(p + 28, static_cast<std::uint16_t>(points.size()));
  put_le16s(p + 30, header.mounting_yaw_ticks);
  put_le16s(p + 32, header.mounting_pitch_ticks);
  put_le16s(p + 34, header.mounting_roll_ticks);
  put_le16s(p + 36, header.mounting_x_cm);
  put_le16s(p + 38, header.mounting_y_cm);
  put_le16s(p + 40, header.mounting_z_cm);
  put_le16(p + 42, header.scan_flags);
  for (std::size_t i = 0; i < points.size(); ++i) write_point(p + kScanHeaderSize + i * kScanPointSize, points[i]);
}

// --- errors and warnings --------------------------------------------------------------------------

std::optional<ErrorWarning> decode_error_warning(Bytes payload) {
  if (payload.size() != kErrorWarningSize) return std::nullopt;
  const std::uint8_t* p = payload.data();
  return ErrorWarning{le16(p), le16(p + 2), le16(p + 4), le16(p + 6)};
}

void encode_error_warning(const ErrorWarning& ew, Ntp64 message_time, std::vector<std::uint8_t>& out) {
  std::array<std::uint8_t, kErrorWarningSize> p{};
  put_le16(p.data(), ew.error1);
  put_le16(p.data() + 2, ew.error2);
  put_le16(p.data() + 4, ew.warning1);
  put_le16(p.data() + 6, ew.warning2);
  append_message(data_type::kErrorWarning, p, message_time, out);
}

std::string_view error_warning_bit_name(int flat_bit) {
  // SICK's bit order (§7); APD bits 8/9 as SICK: under, then over (§14).
  static constexpr std::array<std::string_view, kErrorWarningBits> kNames = {
      // error register 1
      "error1.internal_error", "error1.motor_fault_1", "error1.scan_buffer_incomplete",
      "error1.scan_buffer_overflow", "error1.contact_support", "error1.bit5", "error1.bit6", "error1.bit7",
      "error1.apd_under_temperature", "error1.apd_over_temperature", "error1.motor_fault_2",
      "error1.motor_fault_3", "error1.motor_fault_4", "error1.motor_fault_5", "error1.bit14", "error1.bit15",
      // error register 2
      "error2.no_scan_data", "error2.internal_communication", "error2.incorrect_scan_data",
      "error2.fpga_not_configurable", "error2.incorrect_configuration_data",
      "error2.incorrect_configuration_parameters", "error2.data_processing_timeout", "error2.contact_support",
      "error2.bit8", "error2.flexres_parameter", "error2.bit10", "error2.bit11", "error2.bit12",
      "error2.bit13", "error2.bit14", "error2.bit15",
      // warning register 1
      "warning1.internal_communication", "warning1.bit1", "warning1.bit2", "warning1.temperature_low",
      "warning1.temperature_high", "warning1.bit5", "warning1.bit6", "warning1.synchronisation",
      "warning1.bit8", "warning1.bit9", "warning1.bit10", "warning1.bit11", "warning1.start_pulse_missing_laser1",
      "warning1.start_pulse_missing_laser2", "warning1.bit14", "warning1.bit15",
      // warning register 2
      "warning2.can_blocked", "warning2.ethernet_blocked", "warning2.incorrect_can_message", "warning2.bit3",
      "warning2.ethernet_receive_error", "warning2.incorrect_command", "warning2.flash_access",
      "warning2.internal_overflow", "warning2.ego_motion_missing", "warning2.incorrect_mounting",
      "warning2.no_object_computation", "warning2.bit11", "warning2.bit12", "warning2.bit13",
      "warning2.bit14", "warning2.bit15"};
  if (flat_bit < 0 || flat_bit >= kErrorWarningBits) return "unknown";
  return kNames[static_cast<std::size_t>(flat_bit)];
}

// --- commands and replies -------------------------------------------------------------------------

CommandMessage encode_reset() { return make_command(command::kReset, 4, 0, 0, false, false); }
CommandMessage encode_get_status() { return make_command(command::kGetStatus, 4, 0, 0, false, false); }
CommandMessage encode_save_config() { return make_command(command::kSaveConfig, 4, 0, 0, false, false); }
CommandMessage encode_set_parameter(std::uint16_t index, std::uint32_t value) {
  return make_command(command::kSetParameter, 10, index, value, true, true);
}
CommandMessage encode_get_parameter(std::uint16_t index) {
  return make_command(command::kGetParameter, 6, index, 0, true, false);
}
CommandMessage encode_start_measure() { return make_command(command::kStartMeasure, 4, 0, 0, false, false); }
CommandMessage encode_stop_measure() { return make_command(command::kStopMeasure, 4, 0, 0, false, false); }
// NTP: 4 reserved bytes after the ID (offsets 2..5), the UINT32 at offset 6 (§10.2).
CommandMessage encode_set_ntp_seconds(std::uint32_t seconds) {
  return make_command(command::kSetNtpSeconds, 10, 0, seconds, false, true);
}
CommandMessage encode_set_ntp_fraction(std::uint32_t fraction) {
  return make_command(command::kSetNtpFraction, 10, 0, fraction, false, true);
}

std::optional<DecodedCommand> decode_command(Bytes payload) {
  if (payload.size() < 4) return std::nullopt;
  const std::uint8_t* p = payload.data();
  DecodedCommand c;
  c.id = le16(p);
  c.reserved = le16(p + 2);
  switch (c.id) {
    case command::kSetParameter:
      if (payload.size() < 10) return std::nullopt;
      c.index = le16(p + 4);
      c.value = le32(p + 6);
      break;
    case command::kGetParameter:
      if (payload.size() < 6) return std::nullopt;
      c.index = le16(p + 4);
      break;
    case command::kSetNtpSeconds:
    case command::kSetNtpFraction:
      if (payload.size() < 10) return std::nullopt;
      c.value = le32(p + 6);
      break;
    default:
      break;
  }
  return c;
}

std::optional<Reply> decode_reply(Bytes payload) {
  if (payload.size() < 2) return std::nullopt;
  const std::uint16_t id = le16(payload.data());
  Reply r;
  r.failed = (id & command::kFailureBit) != 0;
  r.command = static_cast<std::uint16_t>(id & ~command::kFailureBit);
  r.data = payload.subspan(2);
  return r;
}

void encode_reply(std::uint16_t command_id, bool failed, Bytes data, std::vector<std::uint8_t>& out) {
  std::array<std::uint8_t, 2 + kMaxCommandPayloadSize> p{};
  const std::size_t n = std::min<std::size_t>(data.size(), kMaxCommandPayloadSize - 2);
  put_le16(p.data(), static_cast<std::uint16_t>(command_id | (failed ? command::kFailureBit : 0)));
  if (n > 0) std::memcpy(p.data() + 2, data.data(), n);
  append_message(data_type::kReply, Bytes{p.data(), 2 + n}, Ntp64{}, out);
}

std::optional<double> StatusReply::temperature_c() const {
  if (temperature_raw >= 0x7FFF) return std::nullopt;
  return -(static_cast<double>(temperature_raw) - 579.2364) / 3.63;
}

std::optional<StatusReply> decode_status_reply(Bytes data) {
  if (data.size() < kStatusReplyDataSize) return std::nullopt;
  // Offsets below are those of §10.3, where the reply ID sits at 0 and `data` starts at 2.
  const auto p = [&data](std::size_t off) { return data.data() + (off - 2); };
  StatusReply s;
  s.firmware_version = le16(p(2));
  s.fpga_version = le16(p(4));
  s.scanner_status = le16(p(6));
  s.reserved = le32(p(8));
  s.temperature_raw = le16(p(12));
  s.serial0 = le16(p(14));
  s.serial1 = le16(p(16));
  s.reserved2 = le16(p(18));
  for (std::size_t i = 0; i < 3; ++i) {
    s.fpga_date[i] = le16(p(20 + 2 * i));
    s.dsp_date[i] = le16(p(26 + 2 * i));
  }
  return s;
}

std::array<std::uint8_t, kStatusReplyDataSize> encode_status_reply(const StatusReply& s) {
  std::array<std::uint8_t, kStatusReplyDataSize> out{};
  const auto p = [&out](std::size_t off) { return out.data() + (off - 2); };  // §10.3 offsets
  put_le16(p(2), s.firmware_version);
  put_le16(p(4), s.fpga_version);
  put_le16(p(6), s.scanner_status);
  put_le32(p(8), s.reserved);
  put_le16(p(12), s.temperature_raw);
  put_le16(p(14), s.serial0);
  put_le16(p(16), s.serial1);
  put_le16(p(18), s.reserved2);
  for (std::size_t i = 0; i < 3; ++i) {
    put_le16(p(20 + 2 * i), s.fpga_date[i]);
    put_le16(p(26 + 2 * i), s.dsp_date[i]);
  }
  return out;
}

std::optional<ParameterReply> decode_parameter_reply(Bytes data) {
  if (data.size() < 6) return std::nullopt;
  return ParameterReply{le16(data.data()), le32(data.data() + 2)};
}

std::array<std::uint8_t, 6> encode_parameter_reply(ParameterReply r) {
  std::array<std::uint8_t, 6> out{};
  put_le16(out.data(), r.index);
  put_le32(out.data() + 2, r.value);
  return out;
}

// --- stream decoder -------------------------------------------------------------------------------

StreamDecoder::StreamDecoder(std::size_t initial_capacity) : buf_(std::max<std::size_t>(initial_capacity, 256)) {}

void StreamDecoder::compact() {
  if (begin_ == 0) return;
  if (begin_ < end_) std::memmove(buf_.data(), buf_.data() + begin_, end_ - begin_);
  end_ -= begin_;
  begin_ = 0;
}

std::span<std::uint8_t> StreamDecoder::prepare(std::size_t n) {
  if (buf_.size() - end_ < n) {
    compact();
    if (buf_.size() - end_ < n) buf_.resize(std::max(buf_.size() * 2, end_ + n));
  }
  return {buf_.data() + end_, buf_.size() - end_};
}

void StreamDecoder::commit(std::size_t n) { end_ = std::min(end_ + n, buf_.size()); }

void StreamDecoder::push(Bytes bytes) {
  auto room = prepare(bytes.size());
  if (!bytes.empty()) std::memcpy(room.data(), bytes.data(), bytes.size());
  commit(bytes.size());
}

void StreamDecoder::reset() { begin_ = end_ = 0; }

bool StreamDecoder::next(Frame& out) {
  static constexpr std::array<std::uint8_t, 4> kMagic = {0xAF, 0xFE, 0xC0, 0xC2};
  for (;;) {
    const std::size_t avail = end_ - begin_;
    if (avail < kMagic.size()) return false;
    const std::uint8_t* first = buf_.data() + begin_;
    const std::uint8_t* last = buf_.data() + end_;
    const std::uint8_t* m = std::search(first, last, kMagic.begin(), kMagic.end());
    if (m == last) {
      // Keep the last 3 bytes: they may be the start of a magic word split over two reads.
      bytes_skipped_ += avail - 3;
      begin_ = end_ - 3;
      return false;
    }
    if (m != first) {
      bytes_skipped_ += static_cast<std::size_t>(m - first);
      begin_ += static_cast<std::size_t>(m - first);
    }
    if (end_ - begin_ < kHeaderSize) return false;
    const std::optional<MessageHeader> h = read_header({buf_.data() + begin_, kHeaderSize});
    bool ok = h && plausible_size(h->data_type, h->size);
    if (ok && h->data_type == data_type::kScan) {
      // 44 + 10·N can only be checked once the scan header is here.
      if (end_ - begin_ < kHeaderSize + kScanHeaderSize) return false;
      ok = scan_size_matches(h->size, {buf_.data() + begin_ + kHeaderSize, kScanHeaderSize});
    }
    if (!ok) {
      // A corrupt message: count it, step past its magic word and search again; the rest of its
      // bytes are then skipped (and counted) by the search.
      ++malformed_;
      ++bytes_skipped_;
      ++begin_;
      continue;
    }
    const std::size_t total = kHeaderSize + h->size;
    if (end_ - begin_ < total) {
      if (buf_.size() - begin_ < total) {
        compact();
        if (buf_.size() < total) buf_.resize(total);
      }
      return false;
    }
    out.header = *h;
    out.payload = Bytes{buf_.data() + begin_ + kHeaderSize, h->size};
    begin_ += total;
    ++frames_;
    if (begin_ == end_) begin_ = end_ = 0;
    return true;
  }
}

// --- geometry -------------------------------------------------------------------------------------

double angle_from_ticks(std::int32_t ticks, std::uint16_t ticks_per_rotation) {
  const double tpr = ticks_per_rotation == 0 ? static_cast<double>(kTicksPerRotation) : static_cast<double>(ticks_per_rotation);
  double a = 2.0 * std::numbers::pi * static_cast<double>(ticks) / tpr;
  // Normalise to (-pi, pi] (§5), in constant time: a corrupt header with 1 tick per rotation
  // makes an angle up to 32 767 turns, which a loop subtracting 2π walked one turn at a time.
  if (a > std::numbers::pi || a <= -std::numbers::pi) {
    a = std::remainder(a, 2.0 * std::numbers::pi);
    if (a <= -std::numbers::pi) a += 2.0 * std::numbers::pi;
  }
  return a;
}

std::int16_t ticks_from_angle(double angle_rad, std::uint16_t ticks_per_rotation) {
  const double t = std::round(angle_rad * static_cast<double>(ticks_per_rotation) / (2.0 * std::numbers::pi));
  return static_cast<std::int16_t>(std::clamp(t, -32768.0, 32767.0));
}

double elevation_rad(int layer, double h_rad, std::uint16_t scan_flags, const ConversionParams& params) {
  // Nominal plane elevations: layer 0 lowest, 0.8 deg apart (§6.5; include/evigrid/ldmrs_geometry.hpp).
  const double nominal = (static_cast<double>(layer) - 1.5) * 0.8 * kDegToRad;
  if (params.beam_tilt_rad == 0.0) return nominal;
  const double tau = params.beam_tilt_rad * std::numbers::sqrt2 * std::sin(std::numbers::pi / 4.0 - h_rad / 2.0);
  double sign = (scan_flags & kScanFlagRearMirror) != 0 ? 1.0 : -1.0;
  if (params.upside_down) sign = -sign;
  return nominal + sign * tau;
}

LaserPoint to_laser_point(const WirePoint& w, std::uint16_t scan_flags, std::uint16_t ticks_per_rotation,
                          const ConversionParams& params) {
  const double h = angle_from_ticks(w.angle_ticks, ticks_per_rotation);
  const double e = elevation_rad(w.layer, h, scan_flags, params);
  const double r = static_cast<double>(w.distance_cm) * 0.01;
  // DIN 70000 (x forward, y left, z up) -> RobotCar (x forward, y right, z down): flip y and z.
  Eigen::Vector3d p(r * std::cos(e) * std::cos(h), -r * std::cos(e) * std::sin(h), -r * std::sin(e));
  if (params.mounting) p = *params.mounting * p;
  LaserPoint lp;
  lp.x_m = static_cast<float>(p.x());
  lp.y_m = static_cast<float>(p.y());
  lp.z_m = static_cast<float>(p.z());
  lp.echo_width_m = static_cast<float>(static_cast<double>(w.echo_width_cm) * 0.01);
  lp.layer = static_cast<std::int8_t>(w.layer);
  lp.echo = w.echo;
  lp.flags = w.flags;
  return lp;
}

WirePoint to_wire_point(double x_m, double y_m, double z_m) {
  WirePoint w;
  const double r = std::sqrt(x_m * x_m + y_m * y_m + z_m * z_m);
  w.angle_ticks = ticks_from_angle(std::atan2(-y_m, x_m));
  w.distance_cm = static_cast<std::uint16_t>(std::clamp(std::round(r * 100.0), 0.0, 65535.0));
  const std::int8_t layer = layer_from_elevation(x_m, y_m, z_m);
  w.layer = static_cast<std::uint8_t>(layer < 0 ? 0 : layer);
  return w;
}

}  // namespace evigrid::drivers::ldmrs
