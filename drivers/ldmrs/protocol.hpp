// SICK LD-MRS / ibeo LUX binary protocol on TCP 12002: pure encode/decode, no sockets, no threads.
// Everything here follows /work/shared/reference/ldmrs-protocol.md (section numbers cited below):
// the 24-byte big-endian data header (§3) with magic-word resynchronisation (§12), scan data 0x2202
// (§6), errors/warnings 0x2030 (§7), commands 0x2010 and replies 0x2020 (§10), NTP64 in both byte
// orders (§5) and the polar-to-Cartesian conversion into evigrid::LaserPoint (§6.5).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include "evigrid/geometry.hpp"
#include "evigrid/messages.hpp"
#include "evigrid/time.hpp"

namespace evigrid::drivers::ldmrs {

using Bytes = std::span<const std::uint8_t>;

// --- constants (§3, §4, §6) -----------------------------------------------------------------------
inline constexpr std::uint32_t kMagicWord = 0xAFFEC0C2;
inline constexpr std::size_t kHeaderSize = 24;
inline constexpr std::size_t kScanHeaderSize = 44;
inline constexpr std::size_t kScanPointSize = 10;
inline constexpr std::size_t kErrorWarningSize = 16;
/// The largest payload any message may announce: a scan with 65535 points (§1: never hard-code a
/// smaller limit). Anything larger is a corrupt size field.
inline constexpr std::uint32_t kMaxPayloadSize = kScanHeaderSize + kScanPointSize * 65535U;
/// Commands and replies are short (§10.2: at most 32 bytes); a larger size is corrupt.
inline constexpr std::uint32_t kMaxCommandPayloadSize = 64;
inline constexpr std::uint16_t kTicksPerRotation = 11520;  // 1/32 deg per tick
inline constexpr std::uint8_t kDeviceId = 0x07;             // what SICK/ibeo examples send
inline constexpr std::uint32_t kNtpUnixOffsetS = 2208988800U;  // 1900-01-01 -> 1970-01-01 [s]
/// Scan flag bit 10: mirror side, 0 front, 1 rear (§6.3).
inline constexpr std::uint16_t kScanFlagRearMirror = 1U << 10;

namespace data_type {
inline constexpr std::uint16_t kCommand = 0x2010;
inline constexpr std::uint16_t kReply = 0x2020;
inline constexpr std::uint16_t kErrorWarning = 0x2030;
inline constexpr std::uint16_t kScan = 0x2202;
inline constexpr std::uint16_t kObjects = 0x2221;
inline constexpr std::uint16_t kVehicleState = 0x2805;
inline constexpr std::uint16_t kSensorInfo = 0x7100;
}  // namespace data_type

namespace command {
inline constexpr std::uint16_t kReset = 0x0000;  // gets no reply (§10.1)
inline constexpr std::uint16_t kGetStatus = 0x0001;
inline constexpr std::uint16_t kSaveConfig = 0x0004;
inline constexpr std::uint16_t kSetParameter = 0x0010;
inline constexpr std::uint16_t kGetParameter = 0x0011;
inline constexpr std::uint16_t kResetDefaults = 0x001A;
inline constexpr std::uint16_t kStartMeasure = 0x0020;
inline constexpr std::uint16_t kStopMeasure = 0x0021;
inline constexpr std::uint16_t kSetNtpSeconds = 0x0030;
inline constexpr std::uint16_t kSetNtpFraction = 0x0031;
/// A failed command's reply ID is the command ID + 0x8000 (§10.1).
inline constexpr std::uint16_t kFailureBit = 0x8000;
}  // namespace command

namespace param {
inline constexpr std::uint16_t kDataOutputFlags = 0x1012;  // bit set = output disabled (§13.16)
inline constexpr std::uint16_t kStartAngle = 0x1100;       // INT16 ticks
inline constexpr std::uint16_t kEndAngle = 0x1101;         // INT16 ticks
inline constexpr std::uint16_t kScanFrequency = 0x1102;    // 1/256 Hz
inline constexpr std::uint16_t kSyncAngleOffset = 0x1103;
inline constexpr std::uint16_t kResolutionType = 0x1104;
inline constexpr std::uint16_t kTicksPerRotation = 0x1105;
inline constexpr std::uint16_t kUpsideDown = 0x1109;
inline constexpr std::uint16_t kBeamTilt = 0x3302;  // INT16, 1/10000 rad
}  // namespace param

/// Data output flags (§10.4 0x1012, inverted logic): scans (bit 0) and errors/warnings (bit 4) on,
/// everything else off.
inline constexpr std::uint16_t kOutputScansAndErrors = 0xFFEE;
inline constexpr std::uint16_t kOutputScanBit = 0x0001;
inline constexpr std::uint16_t kOutputErrorBit = 0x0010;

/// Scan frequency parameter values (§10.4 0x1102).
inline constexpr std::uint16_t kFrequency12_5Hz = 3200;
inline constexpr std::uint16_t kFrequency25Hz = 6400;
inline constexpr std::uint16_t kFrequency50Hz = 12800;

// --- NTP64 (§5) -----------------------------------------------------------------------------------
struct Ntp64 {
  std::uint32_t seconds = 0;   // since 1900-01-01 00:00:00 UTC
  std::uint32_t fraction = 0;  // 2^-32 s
  friend bool operator==(const Ntp64&, const Ntp64&) = default;
};
/// Rounded to the nearest microsecond.
Timestamp to_timestamp(Ntp64 t);
Ntp64 to_ntp(Timestamp t);
/// Header form: big-endian, seconds first on the wire.
Ntp64 read_ntp_header(const std::uint8_t* p);
void write_ntp_header(std::uint8_t* p, Ntp64 t);
/// Payload form: one little-endian UINT64, so the fraction comes first (bytes +0..+3).
Ntp64 read_ntp_payload(const std::uint8_t* p);
void write_ntp_payload(std::uint8_t* p, Ntp64 t);

// --- data header (§3) -----------------------------------------------------------------------------
struct MessageHeader {
  std::uint32_t previous_size = 0;
  std::uint32_t size = 0;  // payload bytes, without the 24-byte header
  std::uint8_t device_id = kDeviceId;
  std::uint16_t data_type = 0;
  Ntp64 time;
  friend bool operator==(const MessageHeader&, const MessageHeader&) = default;
};
void write_header(std::uint8_t* p, const MessageHeader& h);
/// Decodes 24 bytes; nullopt when the magic word is missing or fewer than 24 bytes are given.
std::optional<MessageHeader> read_header(Bytes bytes);
/// Whether `size` can be the payload size of a message of `type` (§12): 16 for 0x2030, at least 44
/// for 0x2202 (the 44 + 10·N check needs the scan header, see scan_size_matches), a short payload
/// for commands and replies, at most kMaxPayloadSize for anything.
bool plausible_size(std::uint16_t type, std::uint32_t size);
/// For 0x2202: size == 44 + 10·N with N read from the scan header at payload offset 28.
bool scan_size_matches(std::uint32_t size, Bytes first_44_payload_bytes);

// --- scan data 0x2202 (§6) ------------------------------------------------------------------------
/// The 44-byte scan header, every field (§6.1; bytes 30-43 as ibeo documents them, §14).
struct ScanHeader {
  std::uint16_t scan_number = 0;
  std::uint16_t scanner_status = 0;
  std::uint16_t sync_phase_offset = 0;  // × 409.6 ns
  Ntp64 start_time;
  Ntp64 end_time;
  std::uint16_t ticks_per_rotation = kTicksPerRotation;
  std::int16_t start_angle_ticks = 0;
  std::int16_t end_angle_ticks = 0;
  std::uint16_t point_count = 0;
  std::int16_t mounting_yaw_ticks = 0;
  std::int16_t mounting_pitch_ticks = 0;
  std::int16_t mounting_roll_ticks = 0;
  std::int16_t mounting_x_cm = 0;
  std::int16_t mounting_y_cm = 0;
  std::int16_t mounting_z_cm = 0;
  std::uint16_t scan_flags = 0;
  friend bool operator==(const ScanHeader&, const ScanHeader&) = default;
};

/// One 10-byte scan point as on the wire (§6.4).
struct WirePoint {
  std::uint8_t layer = 0;  // low nibble of byte 0
  std::uint8_t echo = 0;   // high nibble of byte 0, shifted down
  std::uint8_t flags = 0;  // LaserPointFlags
  std::int16_t angle_ticks = 0;
  std::uint16_t distance_cm = 0;
  std::uint16_t echo_width_cm = 0;
  std::uint16_t reserved = 0;
  friend bool operator==(const WirePoint&, const WirePoint&) = default;
};

/// A decoded scan payload: the header and a view of the point bytes (decode each with point()).
struct ScanView {
  ScanHeader header;
  Bytes point_bytes;
  [[nodiscard]] std::size_t size() const { return point_bytes.size() / kScanPointSize; }
  [[nodiscard]] WirePoint point(std::size_t i) const;
};
/// nullopt unless payload.size() == 44 + 10·N.
std::optional<ScanView> decode_scan(Bytes payload);
/// Appends a complete 0x2202 message (header + payload); header.point_count is set from points.
void encode_scan(const ScanHeader& header, std::span<const WirePoint> points, Ntp64 message_time,
                 std::vector<std::uint8_t>& out);
void write_point(std::uint8_t* p, const WirePoint& w);
WirePoint read_point(const std::uint8_t* p);

// --- errors and warnings 0x2030 (§7) --------------------------------------------------------------
struct ErrorWarning {
  std::uint16_t error1 = 0;
  std::uint16_t error2 = 0;
  std::uint16_t warning1 = 0;
  std::uint16_t warning2 = 0;
  [[nodiscard]] std::uint16_t reg(int i) const {
    return i == 0 ? error1 : i == 1 ? error2 : i == 2 ? warning1 : warning2;
  }
  friend bool operator==(const ErrorWarning&, const ErrorWarning&) = default;
};
/// 4 registers × 16 bits, flattened as register·16 + bit (register 0 err1, 1 err2, 2 warn1, 3 warn2).
inline constexpr int kErrorWarningBits = 64;
std::optional<ErrorWarning> decode_error_warning(Bytes payload);
void encode_error_warning(const ErrorWarning& ew, Ntp64 message_time, std::vector<std::uint8_t>& out);
/// The name of a flattened bit in SICK's order (§7; APD under-temperature is error1 bit 8, over bit
/// 9, §14), e.g. "error1.apd_under_temperature"; undocumented bits are "warning2.bit11".
std::string_view error_warning_bit_name(int flat_bit);
/// True for bits of the two error registers (flat bits 0-31).
inline bool is_error_bit(int flat_bit) { return flat_bit < 32; }

// --- commands 0x2010 and replies 0x2020 (§10) ------------------------------------------------------
/// A complete command message (header + payload), at most 24 + 10 bytes.
struct CommandMessage {
  std::array<std::uint8_t, kHeaderSize + 10> bytes{};
  std::size_t size = 0;
  std::uint16_t id = 0;
  [[nodiscard]] Bytes span() const { return {bytes.data(), size}; }
};
CommandMessage encode_reset();
CommandMessage encode_get_status();
CommandMessage encode_save_config();
/// A 2-byte value goes in the low two bytes; negative INT16 values are masked to 16 bits (§13.15).
CommandMessage encode_set_parameter(std::uint16_t index, std::uint32_t value);
CommandMessage encode_get_parameter(std::uint16_t index);
CommandMessage encode_start_measure();
CommandMessage encode_stop_measure();
CommandMessage encode_set_ntp_seconds(std::uint32_t seconds);
CommandMessage encode_set_ntp_fraction(std::uint32_t fraction);
/// INT16 parameter value as sent in the UINT32 field, and back.
constexpr std::uint32_t param_from_int16(std::int16_t v) { return static_cast<std::uint16_t>(v); }
constexpr std::int16_t int16_from_param(std::uint32_t v) {
  return static_cast<std::int16_t>(static_cast<std::uint16_t>(v & 0xFFFFU));
}

/// A command as the sensor sees it (for the emulator): id, reserved word, and the index/value
/// fields when the command has them (0 otherwise).
struct DecodedCommand {
  std::uint16_t id = 0;
  std::uint16_t reserved = 0;
  std::uint16_t index = 0;   // Set/Get Parameter
  std::uint32_t value = 0;   // Set Parameter; NTP seconds/fraction
};
std::optional<DecodedCommand> decode_command(Bytes payload);

struct Reply {
  std::uint16_t command = 0;  // the command ID this answers (failure bit stripped)
  bool failed = false;        // reply ID had +0x8000
  Bytes data;                 // bytes after the reply ID
};
std::optional<Reply> decode_reply(Bytes payload);
/// Appends a complete 0x2020 message: the reply ID (command | 0x8000 when failed) and `data`.
void encode_reply(std::uint16_t command_id, bool failed, Bytes data, std::vector<std::uint8_t>& out);

/// Get Status reply (§10.3), the fields after the reply ID.
struct StatusReply {
  std::uint16_t firmware_version = 0;
  std::uint16_t fpga_version = 0;
  std::uint16_t scanner_status = 0;
  std::uint32_t reserved = 0;
  std::uint16_t temperature_raw = 0;  // 0xFFFF while measuring
  std::uint16_t serial0 = 0;
  std::uint16_t serial1 = 0;
  std::uint16_t reserved2 = 0;
  std::array<std::uint16_t, 3> fpga_date{};
  std::array<std::uint16_t, 3> dsp_date{};
  /// T = -(raw - 579.2364) / 3.63 [deg C]; nullopt when invalid (raw >= 0x7FFF).
  [[nodiscard]] std::optional<double> temperature_c() const;
  friend bool operator==(const StatusReply&, const StatusReply&) = default;
};
inline constexpr std::size_t kStatusReplyDataSize = 30;
std::optional<StatusReply> decode_status_reply(Bytes data);
std::array<std::uint8_t, kStatusReplyDataSize> encode_status_reply(const StatusReply& s);

/// Get Parameter reply: index and value after the reply ID (6 bytes).
struct ParameterReply {
  std::uint16_t index = 0;
  std::uint32_t value = 0;
};
std::optional<ParameterReply> decode_parameter_reply(Bytes data);
std::array<std::uint8_t, 6> encode_parameter_reply(ParameterReply p);

// --- streaming decoder with resynchronisation (§12) -----------------------------------------------
/// One complete message; `payload` points into the decoder's buffer and stays valid until the next
/// call to prepare() or next().
struct Frame {
  MessageHeader header;
  Bytes payload;
};

/// Turns an arbitrarily chunked byte stream into messages. Bytes before a magic word, and messages
/// whose size field is implausible for their type, are skipped and counted. The buffer grows to the
/// largest message seen and is then reused (no allocation per message after warm-up).
class StreamDecoder {
 public:
  explicit StreamDecoder(std::size_t initial_capacity = 64 * 1024);
  /// Room for at least `n` more bytes; write into it and call commit() with the count written.
  std::span<std::uint8_t> prepare(std::size_t n);
  void commit(std::size_t n);
  /// Copies `bytes` in (prepare + commit).
  void push(Bytes bytes);
  /// The next complete message, or false when more bytes are needed.
  bool next(Frame& out);
  /// Forgets buffered bytes (after a reconnect); counters are kept.
  void reset();

  [[nodiscard]] std::uint64_t bytes_skipped() const { return bytes_skipped_; }
  [[nodiscard]] std::uint64_t malformed() const { return malformed_; }
  [[nodiscard]] std::uint64_t frames() const { return frames_; }
  [[nodiscard]] std::size_t buffered() const { return end_ - begin_; }

 private:
  void compact();
  std::vector<std::uint8_t> buf_;
  std::size_t begin_ = 0;  // first unconsumed byte
  std::size_t end_ = 0;    // one past the last valid byte
  std::uint64_t bytes_skipped_ = 0;
  std::uint64_t malformed_ = 0;
  std::uint64_t frames_ = 0;
};

// --- polar to Cartesian (§6.5) --------------------------------------------------------------------
struct ConversionParams {
  double beam_tilt_rad = 0.0;  // parameter 0x3302 (0 on 4-layer units)
  bool upside_down = false;    // parameter 0x1109: swaps the sign of the tilt term
  /// Applied to every point when set: maps the scanner frame (RobotCar convention) to the output
  /// frame. Unset: points stay in the scanner frame, as LaserScan documents.
  std::optional<Pose3> mounting;
};
/// Horizontal angle of a tick count, normalised to (-pi, pi] [rad].
double angle_from_ticks(std::int32_t ticks, std::uint16_t ticks_per_rotation = kTicksPerRotation);
/// Ticks of an angle, rounded to the nearest tick.
std::int16_t ticks_from_angle(double angle_rad, std::uint16_t ticks_per_rotation = kTicksPerRotation);
/// Elevation (positive up, DIN 70000) of a layer at horizontal angle h [rad]: the layer's nominal
/// elevation minus (front mirror) or plus (rear mirror) the beam-tilt term τ(h) = β·√2·sin(π/4 − h/2).
double elevation_rad(int layer, double h_rad, std::uint16_t scan_flags, const ConversionParams& params);
/// The point in the RobotCar scanner frame (x forward, y right, z down): DIN 70000 with y and z
/// flipped; then the mounting pose when configured.
LaserPoint to_laser_point(const WirePoint& w, std::uint16_t scan_flags, std::uint16_t ticks_per_rotation,
                          const ConversionParams& params);
/// The inverse for a point in the RobotCar scanner frame (no mounting, no tilt): angle, distance and
/// the layer nearest to its elevation (-1 outside the fan maps to layer 0). For the emulator.
WirePoint to_wire_point(double x_m, double y_m, double z_m);

}  // namespace evigrid::drivers::ldmrs
