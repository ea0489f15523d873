// LD-MRS protocol: byte-exact examples from ldmrs-protocol.md §10.5, encode/decode round trips, the
// streaming decoder's resynchronisation, and the polar-to-Cartesian conversion.
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "drivers/ldmrs/protocol.hpp"

namespace evigrid::drivers::ldmrs {
namespace {

using ByteVec = std::vector<std::uint8_t>;

ByteVec bytes_of(const CommandMessage& m) { return ByteVec(m.bytes.begin(), m.bytes.begin() + static_cast<long>(m.size)); }

ByteVec header_bytes(std::uint32_t size, std::uint16_t type) {
  // §10.5: magic, previous size 0, size, reserved 0, device 0x07, type, NTP 0.
  ByteVec h = {0xAF, 0xFE, 0xC0, 0xC2, 0, 0, 0, 0};
  h.push_back(static_cast<std::uint8_t>(size >> 24));
  h.push_back(static_cast<std::uint8_t>(size >> 16));
  h.push_back(static_cast<std::uint8_t>(size >> 8));
  h.push_back(static_cast<std::uint8_t>(size));
  h.push_back(0x00);
  h.push_back(0x07);
  h.push_back(static_cast<std::uint8_t>(type >> 8));
  h.push_back(static_cast<std::uint8_t>(type));
  h.insert(h.end(), 8, 0);
  return h;
}

ByteVec concat(ByteVec a, const ByteVec& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

TEST(LdmrsCommands, GetStatusIsByteExact) {
  const ByteVec expected = concat(header_bytes(4, 0x2010), {0x01, 0x00, 0x00, 0x00});
  EXPECT_EQ(bytes_of(encode_get_status()), expected);
  EXPECT_EQ(expected.size(), 28U);
}

TEST(LdmrsCommands, SetScanFrequency25HzIsByteExact) {
  const ByteVec expected = concat(header_bytes(10, 0x2010), {0x10, 0x00, 0x00, 0x00, 0x02, 0x11, 0x00, 0x19, 0x00, 0x00});
  EXPECT_EQ(bytes_of(encode_set_parameter(param::kScanFrequency, kFrequency25Hz)), expected);
  EXPECT_EQ(expected.size(), 34U);
}

TEST(LdmrsCommands, AngleValuesAreMaskedInt16) {
  const ByteVec start = bytes_of(encode_set_parameter(param::kStartAngle, param_from_int16(1600)));
  EXPECT_EQ(ByteVec(start.begin() + 30, start.end()), (ByteVec{0x40, 0x06, 0x00, 0x00}));
  const ByteVec end = bytes_of(encode_set_parameter(param::kEndAngle, param_from_int16(-1920)));
  EXPECT_EQ(ByteVec(end.begin() + 30, end.end()), (ByteVec{0x80, 0xF8, 0x00, 0x00}));
  EXPECT_EQ(int16_from_param(0x0000F880U), -1920);
}

TEST(LdmrsCommands, OutputFlagsScansAndErrorsIsByteExact) {
  const ByteVec m = bytes_of(encode_set_parameter(param::kDataOutputFlags, kOutputScansAndErrors));
  EXPECT_EQ(ByteVec(m.begin() + 24, m.end()), (ByteVec{0x10, 0x00, 0x00, 0x00, 0x12, 0x10, 0xEE, 0xFF, 0x00, 0x00}));
}

TEST(LdmrsCommands, StartStopAndNtpPayloadsAreByteExact) {
  const ByteVec start = bytes_of(encode_start_measure());
  EXPECT_EQ(ByteVec(start.begin() + 24, start.end()), (ByteVec{0x20, 0x00, 0x00, 0x00}));
  const ByteVec stop = bytes_of(encode_stop_measure());
  EXPECT_EQ(ByteVec(stop.begin() + 24, stop.end()), (ByteVec{0x21, 0x00, 0x00, 0x00}));
  const ByteVec sec = bytes_of(encode_set_ntp_seconds(0x11223344));
  EXPECT_EQ(ByteVec(sec.begin() + 24, sec.end()), (ByteVec{0x30, 0, 0, 0, 0, 0, 0x44, 0x33, 0x22, 0x11}));
  const ByteVec frac = bytes_of(encode_set_ntp_fraction(0xA1B2C3D4));
  EXPECT_EQ(ByteVec(frac.begin() + 24, frac.end()), (ByteVec{0x31, 0, 0, 0, 0, 0, 0xD4, 0xC3, 0xB2, 0xA1}));
  const ByteVec get = bytes_of(encode_get_parameter(param::kBeamTilt));
  EXPECT_EQ(ByteVec(get.begin() + 24, get.end()), (ByteVec{0x11, 0x00, 0x00, 0x00, 0x02, 0x33}));
  EXPECT_EQ(bytes_of(encode_reset()).size(), 28U);
}

TEST(LdmrsCommands, DecodeCommandRoundTrips) {
  const CommandMessage m = encode_set_parameter(param::kEndAngle, param_from_int16(-1920));
  const auto c = decode_command(Bytes(m.bytes.data() + 24, m.size - 24));
  ASSERT_TRUE(c);
  EXPECT_EQ(c->id, command::kSetParameter);
  EXPECT_EQ(c->index, param::kEndAngle);
  EXPECT_EQ(int16_from_param(c->value), -1920);
  const CommandMessage n = encode_set_ntp_seconds(123456);
  const auto d = decode_command(Bytes(n.bytes.data() + 24, n.size - 24));
  ASSERT_TRUE(d);
  EXPECT_EQ(d->value, 123456U);
  EXPECT_FALSE(decode_command(Bytes(m.bytes.data() + 24, 6)));  // Set Parameter cut short
}

TEST(LdmrsReplies, SuccessAndFailureForms) {
  // §10.5: success payload `10 00`, failure `10 80`.
  const ByteVec ok = {0x10, 0x00};
  const ByteVec bad = {0x10, 0x80};
  const auto r1 = decode_reply(ok);
  const auto r2 = decode_reply(bad);
  ASSERT_TRUE(r1 && r2);
  EXPECT_EQ(r1->command, command::kSetParameter);
  EXPECT_FALSE(r1->failed);
  EXPECT_EQ(r2->command, command::kSetParameter);
  EXPECT_TRUE(r2->failed);
  ByteVec wire;
  encode_reply(command::kSetParameter, true, {}, wire);
  EXPECT_EQ(wire, concat(header_bytes(2, 0x2020), bad));
}

TEST(LdmrsReplies, StatusReplyRoundTripsAndHas32BytePayload) {
  StatusReply s;
  s.firmware_version = 0x3035;
  s.fpga_version = 0x123B;
  s.scanner_status = 0x002B;
  s.temperature_raw = 500;
  s.serial0 = 0x0740;
  s.serial1 = 17;
  s.fpga_date = {0x2015, 0x0114, 0x1230};
  s.dsp_date = {0x2014, 0x1231, 0x0800};
  const auto data = encode_status_reply(s);
  ByteVec wire;
  encode_reply(command::kGetStatus, false, data, wire);
  ASSERT_EQ(wire.size(), 24U + 32U);
  EXPECT_EQ(wire[11], 0x20);  // size 00 00 00 20
  EXPECT_EQ(wire[24], 0x01);
  EXPECT_EQ(wire[25], 0x00);
  EXPECT_EQ(wire[26], 0x35);  // firmware LE at offset 2
  EXPECT_EQ(wire[27], 0x30);
  const auto r = decode_reply(Bytes(wire.data() + 24, 32));
  ASSERT_TRUE(r);
  const auto back = decode_status_reply(r->data);
  ASSERT_TRUE(back);
  EXPECT_EQ(*back, s);
  ASSERT_TRUE(back->temperature_c());
  EXPECT_NEAR(*back->temperature_c(), -(500 - 579.2364) / 3.63, 1e-9);
  s.temperature_raw = 0xFFFF;
  EXPECT_FALSE(s.temperature_c());
}

TEST(LdmrsReplies, ParameterReplyRoundTrips) {
  const auto data = encode_parameter_reply({param::kStartAngle, param_from_int16(-12)});
  EXPECT_EQ(data, (std::array<std::uint8_t, 6>{0x00, 0x11, 0xF4, 0xFF, 0x00, 0x00}));
  const auto r = decode_parameter_reply(data);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->index, param::kStartAngle);
  EXPECT_EQ(int16_from_param(r->value), -12);
}

TEST(LdmrsNtp, HeaderIsBigEndianSecondsFirstPayloadIsLittleEndianFractionFirst) {
  const Ntp64 t{0x01020304, 0xA0B0C0D0};
  std::uint8_t h[8];
  write_ntp_header(h, t);
  EXPECT_EQ(ByteVec(h, h + 8), (ByteVec{0x01, 0x02, 0x03, 0x04, 0xA0, 0xB0, 0xC0, 0xD0}));
  EXPECT_EQ(read_ntp_header(h), t);
  std::uint8_t p[8];
  write_ntp_payload(p, t);
  EXPECT_EQ(ByteVec(p, p + 8), (ByteVec{0xD0, 0xC0, 0xB0, 0xA0, 0x04, 0x03, 0x02, 0x01}));
  EXPECT_EQ(read_ntp_payload(p), t);
}

TEST(LdmrsNtp, ConvertsToUnixMicroseconds) {
  // 2 208 988 800 s after 1900 is the Unix epoch; half a second is fraction 2^31.
  EXPECT_EQ(to_micros(to_timestamp(Ntp64{kNtpUnixOffsetS, 0x80000000U})), 500000);
  EXPECT_EQ(to_ntp(from_micros(1500000)), (Ntp64{kNtpUnixOffsetS + 1, 0x80000000U}));
  std::mt19937_64 rng(7);
  for (int i = 0; i < 1000; ++i) {
    // Within NTP era 0 (until 2036).
    const std::int64_t us = static_cast<std::int64_t>(rng() % 2000000000000000ULL);
    EXPECT_EQ(to_micros(to_timestamp(to_ntp(from_micros(us)))), us);
  }
}

ScanHeader sample_header() {
  ScanHeader h;
  h.scan_number = 65535;
  h.scanner_status = 0x0028;
  h.sync_phase_offset = 77;
  h.start_time = Ntp64{3900000000U, 0x11111111U};
  h.end_time = Ntp64{3900000000U, 0x22222222U};
  h.start_angle_ticks = 1600;
  h.end_angle_ticks = -1920;
  h.mounting_yaw_ticks = -5;
  h.mounting_pitch_ticks = 6;
  h.mounting_roll_ticks = -7;
  h.mounting_x_cm = 150;
  h.mounting_y_cm = -3;
  h.mounting_z_cm = 130;
  h.scan_flags = kScanFlagRearMirror | 0x0001;
  return h;
}

TEST(LdmrsScan, PointBytesAreByteExact) {
  WirePoint w;
  w.layer = 3;
  w.echo = 2;
  w.flags = kPointGround | kPointTransparent;
  w.angle_ticks = -1920;
  w.distance_cm = 1234;
  w.echo_width_cm = 56;
  std::uint8_t b[10];
  write_point(b, w);
  EXPECT_EQ(ByteVec(b, b + 10), (ByteVec{0x23, 0x05, 0x80, 0xF8, 0xD2, 0x04, 0x38, 0x00, 0x00, 0x00}));
  const WirePoint back = read_point(b);
  EXPECT_EQ(back, w);
  EXPECT_EQ(back.echo, 2);  // shifted down, not 0x20 (§13.6)
}

TEST(LdmrsScan, EncodeDecodeRoundTripsEveryHeaderField) {
  ScanHeader h = sample_header();
  std::vector<WirePoint> pts;
  for (int i = 0; i < 7; ++i) {
    WirePoint w;
    w.layer = static_cast<std::uint8_t>(i % 4);
    w.echo = static_cast<std::uint8_t>(i % 3);
    w.flags = static_cast<std::uint8_t>(i);
    w.angle_ticks = static_cast<std::int16_t>(1600 - 400 * i);
    w.distance_cm = static_cast<std::uint16_t>(100 * i + 1);
    w.echo_width_cm = static_cast<std::uint16_t>(i);
    pts.push_back(w);
  }
  ByteVec wire;
  encode_scan(h, pts, Ntp64{1, 2}, wire);
  ASSERT_EQ(wire.size(), 24U + 44U + 70U);
  const auto mh = read_header(wire);
  ASSERT_TRUE(mh);
  EXPECT_EQ(mh->data_type, data_type::kScan);
  EXPECT_EQ(mh->size, 44U + 70U);
  EXPECT_EQ(mh->time, (Ntp64{1, 2}));
  // Start angle at payload offset 24 is INT16 LE: 1600 = 40 06; end -1920 = 80 F8.
  EXPECT_EQ(wire[24 + 24], 0x40);
  EXPECT_EQ(wire[24 + 27], 0xF8);
  // Scan start time at payload offset 6, fraction first.
  EXPECT_EQ(wire[24 + 6], 0x11);
  EXPECT_EQ(wire[24 + 13], static_cast<std::uint8_t>(3900000000U >> 24));
  const auto v = decode_scan(Bytes(wire.data() + 24, wire.size() - 24));
  ASSERT_TRUE(v);
  h.point_count = 7;
  EXPECT_EQ(v->header, h);
  ASSERT_EQ(v->size(), 7U);
  for (std::size_t i = 0; i < pts.size(); ++i) EXPECT_EQ(v->point(i), pts[i]);
  EXPECT_FALSE(decode_scan(Bytes(wire.data() + 24, wire.size() - 25)));  // size != 44 + 10·N
}

TEST(LdmrsErrors, DecodesRegistersAndNamesBitsInSickOrder) {
  ErrorWarning ew{0x0100, 0x0010, 0x0080, 0x0020};
  ByteVec wire;
  encode_error_warning(ew, Ntp64{}, wire);
  ASSERT_EQ(wire.size(), 24U + 16U);
  EXPECT_EQ(wire[24], 0x00);
  EXPECT_EQ(wire[25], 0x01);
  const auto back = decode_error_warning(Bytes(wire.data() + 24, 16));
  ASSERT_TRUE(back);
  EXPECT_EQ(*back, ew);
  EXPECT_FALSE(decode_error_warning(Bytes(wire.data() + 24, 15)));
  EXPECT_EQ(error_warning_bit_name(8), "error1.apd_under_temperature");
  EXPECT_EQ(error_warning_bit_name(9), "error1.apd_over_temperature");
  EXPECT_EQ(error_warning_bit_name(16 + 4), "error2.incorrect_configuration_data");
  EXPECT_EQ(error_warning_bit_name(32 + 7), "warning1.synchronisation");
  EXPECT_EQ(error_warning_bit_name(48 + 5), "warning2.incorrect_command");
  EXPECT_EQ(error_warning_bit_name(48 + 11), "warning2.bit11");
  EXPECT_TRUE(is_error_bit(31));
  EXPECT_FALSE(is_error_bit(32));
}

// --- streaming decoder ------------------------------------------------------------------------

ByteVec sample_stream() {
  ByteVec s;
  std::vector<WirePoint> pts(3);
  pts[1].distance_cm = 500;
  encode_scan(sample_header(), pts, Ntp64{}, s);
  encode_error_warning(ErrorWarning{1, 0, 0, 0}, Ntp64{}, s);
  encode_reply(command::kStartMeasure, false, {}, s);
  return s;
}

std::vector<std::uint16_t> decode_all(StreamDecoder& d) {
  std::vector<std::uint16_t> types;
  Frame f;
  while (d.next(f)) types.push_back(f.header.data_type);
  return types;
}

TEST(LdmrsStreamDecoder, DecodesMessagesFedOneByteAtATime) {
  const ByteVec s = sample_stream();
  StreamDecoder d(16);
  std::vector<std::uint16_t> types;
  for (std::uint8_t b : s) {
    d.push(Bytes(&b, 1));
    const auto t = decode_all(d);
    types.insert(types.end(), t.begin(), t.end());
  }
  EXPECT_EQ(types, (std::vector<std::uint16_t>{data_type::kScan, data_type::kErrorWarning, data_type::kReply}));
  EXPECT_EQ(d.bytes_skipped(), 0U);
  EXPECT_EQ(d.malformed(), 0U);
}

TEST(LdmrsStreamDecoder, DecodesRandomChunkings) {
  ByteVec s;
  for (int i = 0; i < 20; ++i) {
    const ByteVec one = sample_stream();
    s.insert(s.end(), one.begin(), one.end());
  }
  std::mt19937 rng(42);
  for (int trial = 0; trial < 20; ++trial) {
    StreamDecoder d(64);
    std::size_t pos = 0;
    std::size_t n = 0;
    while (pos < s.size()) {
      const std::size_t k = std::min<std::size_t>(s.size() - pos, 1 + rng() % 97);
      d.push(Bytes(s.data() + pos, k));
      pos += k;
      n += decode_all(d).size();
    }
    EXPECT_EQ(n, 60U);
    EXPECT_EQ(d.bytes_skipped(), 0U);
  }
}

TEST(LdmrsStreamDecoder, SkipsAndCountsGarbageIncludingPartialMagic) {
  const ByteVec msg = sample_stream();
  // Garbage that contains a magic-word prefix (AF FE C0) without completing it.
  const ByteVec garbage = {0x01, 0xAF, 0xFE, 0xC0, 0x00, 0xAF, 0x02, 0x03, 0xAF, 0xFE};
  const ByteVec s = concat(concat(garbage, msg), garbage);
  StreamDecoder d;
  d.push(s);
  EXPECT_EQ(decode_all(d).size(), 3U);
  d.push(msg);
  EXPECT_EQ(decode_all(d).size(), 3U);
  EXPECT_EQ(d.bytes_skipped(), 2 * garbage.size());
  EXPECT_EQ(d.malformed(), 0U);
}

TEST(LdmrsStreamDecoder, RefusesImplausibleSizesAndResyncs) {
  ByteVec one;
  std::vector<WirePoint> pts(4);
  encode_scan(sample_header(), pts, Ntp64{}, one);
  const ByteVec good = one;
  // A scan whose size field says 10 bytes more than 44 + 10·N.
  ByteVec bad_scan = one;
  bad_scan[11] = static_cast<std::uint8_t>(bad_scan[11] + 10);
  // An error message with size 18 instead of 16.
  ByteVec bad_err;
  encode_error_warning(ErrorWarning{}, Ntp64{}, bad_err);
  bad_err[11] = 18;
  // An unknown type with an absurd size.
  ByteVec bad_unknown = header_bytes(0x7FFFFFFF, 0x1234);
  const ByteVec s = concat(concat(concat(concat(bad_scan, good), bad_err), bad_unknown), good);
  StreamDecoder d;
  d.push(s);
  EXPECT_EQ(decode_all(d), (std::vector<std::uint16_t>{data_type::kScan, data_type::kScan}));
  EXPECT_EQ(d.malformed(), 3U);
  EXPECT_EQ(d.bytes_skipped(), bad_scan.size() + bad_err.size() + bad_unknown.size());
}

TEST(LdmrsStreamDecoder, SkipsUnknownTypesBySize) {
  ByteVec s = header_bytes(46, data_type::kVehicleState);
  s.insert(s.end(), 46, 0xAF);  // payload bytes that look like magic prefixes do not matter
  encode_reply(command::kStopMeasure, false, {}, s);
  StreamDecoder d;
  d.push(s);
  EXPECT_EQ(decode_all(d), (std::vector<std::uint16_t>{data_type::kVehicleState, data_type::kReply}));
  EXPECT_EQ(d.bytes_skipped(), 0U);
}

TEST(LdmrsStreamDecoder, BufferStopsGrowingAfterWarmUp) {
  const ByteVec s = sample_stream();
  StreamDecoder d(32);
  for (int i = 0; i < 3; ++i) {
    d.push(s);
    decode_all(d);
  }
  const std::size_t cap = d.prepare(0).size() + d.buffered();
  for (int i = 0; i < 100; ++i) {
    d.push(s);
    EXPECT_EQ(decode_all(d).size(), 3U);
  }
  EXPECT_EQ(d.prepare(0).size() + d.buffered(), cap);
}

// --- geometry ---------------------------------------------------------------------------------

TEST(LdmrsGeometry, AnglesFromTicksAreSignedAndNormalised) {
  EXPECT_NEAR(angle_from_ticks(1600), 50.0 * std::numbers::pi / 180.0, 1e-12);
  EXPECT_NEAR(angle_from_ticks(-1920), -60.0 * std::numbers::pi / 180.0, 1e-12);
  EXPECT_NEAR(angle_from_ticks(5760), std::numbers::pi, 1e-12);
  EXPECT_NEAR(angle_from_ticks(-5760), std::numbers::pi, 1e-12);
  EXPECT_NEAR(angle_from_ticks(6000), angle_from_ticks(6000 - 11520), 1e-12);
  EXPECT_EQ(ticks_from_angle(angle_from_ticks(-1919)), -1919);
  // A corrupt tick scale (1 per rotation) still gives an angle in (−π, π], in constant time.
  EXPECT_NEAR(angle_from_ticks(3, 1), 0.0, 1e-9);
  EXPECT_NEAR(angle_from_ticks(32767, 4), std::numbers::pi / 2.0 * 3.0 - 2.0 * std::numbers::pi, 1e-9);
  EXPECT_NEAR(angle_from_ticks(-1, 2), std::numbers::pi, 1e-12);
  EXPECT_NEAR(angle_from_ticks(1, 2), std::numbers::pi, 1e-12);
}

TEST(LdmrsGeometry, PointToTheLeftAndUpFlipsToRobotCarFrame) {
  // 10 m at +90 deg (DIN: left) on layer 3 (+1.2 deg, up): RobotCar y negative (right positive),
  // z negative (down positive).
  WirePoint w;
  w.layer = 3;
  w.angle_ticks = 2880;
  w.distance_cm = 1000;
  w.echo_width_cm = 25;
  const LaserPoint p = to_laser_point(w, 0, kTicksPerRotation, {});
  const double e = 1.2 * std::numbers::pi / 180.0;
  EXPECT_NEAR(p.x_m, 0.0, 1e-5);
  EXPECT_NEAR(p.y_m, -10.0 * std::cos(e), 1e-5);
  EXPECT_NEAR(p.z_m, -10.0 * std::sin(e), 1e-5);
  EXPECT_FLOAT_EQ(p.echo_width_m, 0.25F);
  EXPECT_EQ(p.layer, 3);
  // Straight ahead on layer 0 (-1.2 deg): below the axis, so z > 0.
  w.layer = 0;
  w.angle_ticks = 0;
  const LaserPoint q = to_laser_point(w, 0, kTicksPerRotation, {});
  EXPECT_NEAR(q.x_m, 10.0 * std::cos(e), 1e-5);
  EXPECT_NEAR(q.y_m, 0.0, 1e-6);
  EXPECT_NEAR(q.z_m, 10.0 * std::sin(e), 1e-5);
}

TEST(LdmrsGeometry, BeamTiltPullsFrontDownAndRearUp) {
  ConversionParams cp;
  cp.beam_tilt_rad = 0.01;
  const double nominal = elevation_rad(1, 0.0, 0, ConversionParams{});
  // τ(0) = β.
  EXPECT_NEAR(elevation_rad(1, 0.0, 0, cp), nominal - 0.01, 1e-12);
  EXPECT_NEAR(elevation_rad(1, 0.0, kScanFlagRearMirror, cp), nominal + 0.01, 1e-12);
  // τ(+90 deg) = 0, τ(-90 deg) = β·√2.
  EXPECT_NEAR(elevation_rad(1, std::numbers::pi / 2, 0, cp), nominal, 1e-12);
  EXPECT_NEAR(elevation_rad(1, -std::numbers::pi / 2, 0, cp), nominal - 0.01 * std::numbers::sqrt2, 1e-12);
  cp.upside_down = true;
  EXPECT_NEAR(elevation_rad(1, 0.0, 0, cp), nominal + 0.01, 1e-12);
}

TEST(LdmrsGeometry, MountingPoseAppliedOnlyWhenConfigured) {
  WirePoint w;
  w.layer = 1;
  w.angle_ticks = 0;
  w.distance_cm = 500;
  ConversionParams cp;
  const LaserPoint plain = to_laser_point(w, 0, kTicksPerRotation, cp);
  cp.mounting = pose_from_xyzrpy(1.5, 0.0, -1.0, 0.0, 0.0, std::numbers::pi / 2);
  const LaserPoint moved = to_laser_point(w, 0, kTicksPerRotation, cp);
  // Yaw +90 deg (z down) turns forward into right (+y), then the translation.
  EXPECT_NEAR(moved.x_m, 1.5 - plain.y_m, 1e-5);
  EXPECT_NEAR(moved.y_m, plain.x_m, 1e-5);
  EXPECT_NEAR(moved.z_m, plain.z_m - 1.0, 1e-5);
}

TEST(LdmrsGeometry, WirePointInverseRoundTripsWithinOneCentimetre) {
  for (int layer = 0; layer < 4; ++layer) {
    for (int ticks = -1920; ticks <= 1600; ticks += 37) {
      WirePoint w;
      w.layer = static_cast<std::uint8_t>(layer);
      w.angle_ticks = static_cast<std::int16_t>(ticks);
      w.distance_cm = static_cast<std::uint16_t>(300 + (ticks + 2000) * 3);
      const LaserPoint p = to_laser_point(w, 0, kTicksPerRotation, {});
      const WirePoint back = to_wire_point(p.x_m, p.y_m, p.z_m);
      EXPECT_EQ(back.layer, w.layer);
      EXPECT_EQ(back.angle_ticks, w.angle_ticks);
      EXPECT_NEAR(back.distance_cm, w.distance_cm, 1);
    }
  }
}

}  // namespace
}  // namespace evigrid::drivers::ldmrs
