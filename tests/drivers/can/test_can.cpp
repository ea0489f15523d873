// CAN decoding: signals in both byte orders and signedness, candump logs, LD-MRS frames, the
// frame handler's odometry, and the error for a missing interface.
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <thread>
#include <vector>

#include <net/if.h>

#include <gtest/gtest.h>

#include "drivers/can/candump_log.hpp"
#include "drivers/can/frame_handler.hpp"
#include "drivers/can/ldmrs_can.hpp"
#include "drivers/can/signal.hpp"
#include "drivers/can/socketcan_driver.hpp"

namespace evigrid::drivers::can {
namespace {

CanFrame frame_of(const std::string& line) {
  std::string error;
  auto f = parse_candump_line(line, &error);
  EXPECT_TRUE(f.has_value()) << line << ": " << error;
  return f.value_or(CanFrame{});
}

TEST(CandumpLine, ParsesClassicFrame) {
  const CanFrame f = frame_of("(1436509052.249713) can0 123#DEADBEEF");
  EXPECT_EQ(to_micros(f.stamp), 1436509052249713);
  EXPECT_EQ(f.id, 0x123U);
  EXPECT_FALSE(f.extended);
  ASSERT_EQ(f.len, 4);
  EXPECT_EQ(f.data[0], 0xDE);
  EXPECT_EQ(f.data[3], 0xEF);
}

TEST(CandumpLine, ParsesExtendedRemoteFdAndErrorFrames) {
  const CanFrame ext = frame_of("(1.000001) vcan0 18FEF100#0102");
  EXPECT_TRUE(ext.extended);
  EXPECT_EQ(ext.id, 0x18FEF100U);
  const CanFrame rtr = frame_of("(1.5) can0 321#R");
  EXPECT_TRUE(rtr.remote);
  EXPECT_EQ(to_micros(rtr.stamp), 1500000);
  const CanFrame fd = frame_of("(2.000000) can0 0AB##1" + std::string(24, 'A'));
  EXPECT_TRUE(fd.fd);
  EXPECT_EQ(fd.len, 12);
  const CanFrame err = frame_of("(3.000000) can0 20000004#0004000000000000");
  EXPECT_TRUE(err.error);
  // 8 bytes with a raw DLC of 9..15 (candump's "_X"): the 8 bytes, the DLC kept.
  const CanFrame dlc = frame_of("(4.000000) can0 303#0201F4000000000A_C");
  EXPECT_EQ(dlc.len, 8);
  EXPECT_EQ(dlc.len8_dlc, 0xC);
  EXPECT_EQ(dlc.data[2], 0xF4);
  EXPECT_EQ(dlc.data[7], 0x0A);
}

TEST(CandumpLine, RejectsMalformedLinesSayingWhy) {
  for (const char* bad : {"", "(1.0) can0", "(1.0) can0 12#00", "1.0 can0 123#00", "(1.0) can0 123#0",
                          "(1.0) can0 123#GG", "(1.0) can0 123#000102030405060708", "(x.0) can0 123#00",
                          "(1.0) can0 800#00", "(1.0) can0 123#0011223344556677_8", "(1.0) can0 123#00112233_9",
                          "(1.0) can0 123##0" "00112233445566778899"}) {
    std::string error;
    EXPECT_FALSE(parse_candump_line(bad, &error).has_value()) << bad;
    EXPECT_FALSE(error.empty()) << bad;
  }
  // Bits 30-31 of an 8-digit id are flags candump never writes: refused, not masked away.
  for (const char* flagged : {"(1.0) can0 98FEF100#01", "(1.0) can0 40000123#01", "(1.0) can0 E0000004#00"}) {
    std::string why;
    EXPECT_FALSE(parse_candump_line(flagged, &why).has_value()) << flagged;
    EXPECT_NE(why.find("bit 30 or 31"), std::string::npos) << why;
  }
  // Seconds whose microseconds overflow the stamp (found by tests/fuzz/fuzz_candump.cpp: UB before).
  std::string error;
  EXPECT_FALSE(parse_candump_line("(14365036509052.249713) can0 123#00", &error).has_value());
  EXPECT_EQ(error, "timestamp seconds out of range");
  EXPECT_TRUE(parse_candump_line("(9223372036853.000000) can0 123#00", &error).has_value());
}

TEST(CandumpLine, FormatRoundTrips) {
  for (const char* line : {"(1436509052.249713) can0 123#DEADBEEF", "(1.000001) can0 18FEF100#0102",
                           "(1.500000) can0 321#R", "(1.600000) can0 321#R6", "(7.000042) can0 0AB##0" "00112233445566778899AABB",
                           "(3.000000) can0 20000004#0004000000000000", "(0.000000) can0 7FF#",
                           "(4.000000) can0 303#0201F4000000000A_C"}) {
    const CanFrame f = frame_of(line);
    EXPECT_EQ(format_candump_line(f, "can0"), line);
  }
}

TEST(CanSignal, DecodesBigEndianSigned) {
  CanFrame f = frame_of("(0.0) can0 303#02FF38000000");  // 0xFF38 = -200
  SignalSpec s{0x303, false, 1, 2, ByteOrder::kBigEndian, true, 0.01, 0.0};
  EXPECT_DOUBLE_EQ(*decode_signal(f, s), -2.0);
  s.is_signed = false;
  EXPECT_DOUBLE_EQ(*decode_signal(f, s), 65336 * 0.01);
}

TEST(CanSignal, DecodesLittleEndianWithOffset) {
  CanFrame f = frame_of("(0.0) can0 0B4#0000E8030000");  // bytes 2..3 LE = 0x03E8 = 1000
  SignalSpec s{0x0B4, false, 2, 2, ByteOrder::kLittleEndian, false, 0.01, -5.0};
  EXPECT_DOUBLE_EQ(*decode_signal(f, s), 5.0);
  s.order = ByteOrder::kBigEndian;  // 0xE803 = 59395
  EXPECT_DOUBLE_EQ(*decode_signal(f, s), 59395 * 0.01 - 5.0);
}

TEST(CanSignal, SignExtendsOddLengths) {
  CanFrame f = frame_of("(0.0) can0 100#FFFFFE");  // 3 bytes BE = -2
  SignalSpec s{0x100, false, 0, 3, ByteOrder::kBigEndian, true, 1.0, 0.0};
  EXPECT_EQ(*decode_raw(f, s), -2);
  SignalSpec one{0x100, false, 2, 1, ByteOrder::kLittleEndian, true, 1.0, 0.0};
  EXPECT_EQ(*decode_raw(f, one), -2);
}

TEST(CanSignal, WrongIdOrShortFrameIsNotDecoded) {
  CanFrame f = frame_of("(0.0) can0 303#02FF");
  SignalSpec s{0x303, false, 1, 2, ByteOrder::kBigEndian, true, 0.01, 0.0};
  EXPECT_FALSE(decode_signal(f, s).has_value());  // needs bytes 1..2, only 0..1 present
  s.id = 0x304;
  EXPECT_FALSE(decode_signal(frame_of("(0.0) can0 303#02FF38"), s).has_value());
}

TEST(CanSignal, EncodeDecodeRoundTripSaturates) {
  SignalSpec s{0x200, false, 0, 2, ByteOrder::kLittleEndian, true, 0.001, 0.0};
  CanFrame f;
  encode_signal(f, s, -1.234);
  EXPECT_NEAR(*decode_signal(f, s), -1.234, 1e-9);
  encode_signal(f, s, 1e9);
  EXPECT_DOUBLE_EQ(*decode_signal(f, s), 32.767);
  // NaN has no raw value: refused, the frame left as it was (the cast would be undefined).
  EXPECT_FALSE(encode_signal(f, s, std::nan("")));
  EXPECT_DOUBLE_EQ(*decode_signal(f, s), 32.767);
  EXPECT_TRUE(encode_signal(f, s, -std::numeric_limits<double>::infinity()));
  EXPECT_DOUBLE_EQ(*decode_signal(f, s), -32.768);
}

TEST(LdmrsCan, DecodesStatusRegistersLittleEndian) {
  const CanFrame f = frame_of("(0.0) can0 50F#0001020000002000");
  auto st = decode_ldmrs_status(f, 0x500);
  ASSERT_TRUE(st);
  EXPECT_EQ(st->error1, 0x0100);   // bit 8: APD under-temperature
  EXPECT_EQ(st->error2, 0x0002);
  EXPECT_EQ(st->warning1, 0x0000);
  EXPECT_EQ(st->warning2, 0x0020);  // bit 5: incorrect or forbidden command
  EXPECT_FALSE(decode_ldmrs_status(f, 0x600));
  const std::string names = describe_ldmrs_status(*st);
  EXPECT_NE(names.find("error1.apd_under_temperature"), std::string::npos) << names;
  EXPECT_NE(names.find("warning2."), std::string::npos) << names;
}

TEST(LdmrsCan, EgoMotionFramesRoundTrip) {
  const CanFrame v = encode_ego_velocity(-3.21);
  EXPECT_EQ(v.id, 0x303U);
  EXPECT_EQ(v.data[0], 2);
  EXPECT_EQ(v.data[1], 0xFE);  // -321 = 0xFEBF big-endian
  EXPECT_EQ(v.data[2], 0xBF);
  EgoMotionInput in;
  ASSERT_TRUE(decode_ego_motion(v, in));
  EXPECT_NEAR(*in.velocity_mps, -3.21, 1e-9);
  ASSERT_TRUE(decode_ego_motion(encode_ego_yaw_rate(0.1234), in));
  EXPECT_NEAR(*in.yaw_rate_radps, 0.1234, 1e-9);
  CanFrame wrong_version = v;
  wrong_version.data[0] = 1;
  EXPECT_FALSE(decode_ego_motion(wrong_version, in));
}

class CandumpLog : public ::testing::Test {
 protected:
  std::filesystem::path write(const std::string& text) {
    path_ = std::filesystem::temp_directory_path() /
            ("evigrid_candump_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + "_" +
             ::testing::UnitTest::GetInstance()->current_test_info()->name() + ".log");
    std::ofstream(path_) << text;
    return path_;
  }
  void TearDown() override { std::filesystem::remove(path_); }
  std::filesystem::path path_;
};

TEST_F(CandumpLog, OdometryFromConfiguredSignalsBothByteOrders) {
  // Vehicle speed little-endian unsigned on 0x0B4, yaw rate big-endian signed on 0x0B5.
  const auto file = write(
      "(100.000000) can0 0B4#E803\n"        // 1000 · 0.01 = 10 m/s (no yaw rate yet: nothing published)
      "(100.010000) can0 0B5#FF9C\n"        // -100 · 0.001 = -0.1 rad/s -> publish (10, -0.1)
      "(100.020000) can1 0B4#D007\n"        // other interface: skipped
      "(100.030000) can0 0B4#garbage\n"     // malformed: counted
      "(100.040000) can0 0B4#D007\n");      // 2000 · 0.01 = 20 m/s -> publish (20, -0.1)
  CanConfig cfg;
  cfg.odometry.speed = SignalSpec{0x0B4, false, 0, 2, ByteOrder::kLittleEndian, false, 0.01, 0.0};
  cfg.odometry.yaw_rate = SignalSpec{0x0B5, false, 0, 2, ByteOrder::kBigEndian, true, 0.001, 0.0};
  RecordingPublisher<Odometry> out;
  CanFrameHandler handler(cfg, &out, "test");
  const CandumpStats stats = read_candump_log(file, "can0", [&](const CanFrame& f) { handler.handle(f); });
  EXPECT_EQ(stats.frames, 3U);
  EXPECT_EQ(stats.malformed, 1U);
  EXPECT_EQ(stats.other_interface, 1U);
  ASSERT_EQ(out.size(), 2U);
  EXPECT_DOUBLE_EQ(out.messages()[0]->speed_mps, 10.0);
  EXPECT_DOUBLE_EQ(out.messages()[0]->yaw_rate_radps, -0.1);
  EXPECT_EQ(to_micros(out.messages()[0]->stamp), 100010000);
  EXPECT_DOUBLE_EQ(out.messages()[1]->speed_mps, 20.0);
  EXPECT_EQ(out.messages()[1]->seq, 1U);
}

TEST_F(CandumpLog, DefaultDecodesLdmrsEgoFramesAndCountsStatus) {
  const auto file = write(
      "(5.000000) can0 303#02012C0000000000\n"   // 300 · 0.01 = 3 m/s
      "(5.010000) can0 306#02FC180000000000\n"   // -1000 · 0.0001 = -0.1 rad/s
      "(5.020000) can0 50F#0002000000000000\n"   // error1 bit 9: APD over-temperature
      "(5.030000) can0 50F#0000000000000000\n"); // all clear: not a fault
  RecordingPublisher<Odometry> out;
  CanFrameHandler handler(CanConfig{}, &out, "test");
  read_candump_log(file, "", [&](const CanFrame& f) { handler.handle(f); });
  ASSERT_EQ(out.size(), 1U);
  EXPECT_DOUBLE_EQ(out.messages()[0]->speed_mps, 3.0);
  EXPECT_DOUBLE_EQ(out.messages()[0]->yaw_rate_radps, -0.1);
  EXPECT_EQ(handler.counters().ldmrs_status_frames, 1U);
  ASSERT_TRUE(handler.last_ldmrs_status());
  EXPECT_FALSE(any_bit(*handler.last_ldmrs_status()));
}

TEST_F(CandumpLog, FramesWithAConfiguredIdButTooFewBytesAreCounted) {
  // The default signals: speed in bytes 1..2 of 0x303, yaw rate in bytes 1..2 of 0x306, LD-MRS
  // status 8 bytes on 0x50F. A 2-byte speed frame, a 1-byte yaw-rate frame and a 3-byte status
  // frame decode nothing; each is counted (a DLC change on the bus must not silently stop the
  // odometry); an unrelated id is not.
  const auto file = write(
      "(5.000000) can0 303#02FF\n"
      "(5.010000) can0 306#02\n"
      "(5.020000) can0 50F#000102\n"
      "(5.030000) can0 123#02\n"
      "(5.040000) can0 303#02012C\n"
      "(5.050000) can0 306#02FC18\n");
  RecordingPublisher<Odometry> out;
  CanFrameHandler handler(CanConfig{}, &out, "test");
  read_candump_log(file, "", [&](const CanFrame& f) { handler.handle(f); });
  EXPECT_EQ(handler.counters().short_frames, 3U);
  EXPECT_EQ(handler.counters().ldmrs_status_frames, 0U);
  EXPECT_FALSE(handler.last_ldmrs_status());
  ASSERT_EQ(out.size(), 1U);
  EXPECT_DOUBLE_EQ(out.messages()[0]->speed_mps, 3.0);
}

TEST_F(CandumpLog, EgoMotionFramesOfAnotherVersionAreCountedNotDecoded) {
  // The default odometry reads the LD-MRS ego-motion frames, whose byte 0 is the version (2): a
  // version-1 speed frame and a version-3 yaw-rate frame carry values of some other layout, so
  // they are counted and skipped, and the odometry comes from the version-2 frames only.
  const auto file = write(
      "(5.000000) can0 303#01FFFF0000000000\n"
      "(5.010000) can0 306#0300640000000000\n"
      "(5.020000) can0 303#02012C0000000000\n"
      "(5.030000) can0 306#02FC180000000000\n");
  RecordingPublisher<Odometry> out;
  CanFrameHandler handler(CanConfig{}, &out, "test");
  read_candump_log(file, "", [&](const CanFrame& f) { handler.handle(f); });
  EXPECT_EQ(handler.counters().wrong_version_frames, 2U);
  EXPECT_EQ(handler.counters().short_frames, 0U);
  ASSERT_EQ(out.size(), 1U);
  EXPECT_DOUBLE_EQ(out.messages()[0]->speed_mps, 3.0);
  EXPECT_DOUBLE_EQ(out.messages()[0]->yaw_rate_radps, -0.1);
  // A vehicle signal laid out otherwise on one of those ids (value from byte 0) is not checked.
  CanConfig own;
  own.odometry.speed.start_byte = 0;
  own.odometry.use_yaw_rate = false;
  RecordingPublisher<Odometry> own_out;
  CanFrameHandler own_handler(own, &own_out, "test");
  read_candump_log(write("(1.000000) can0 303#012C\n"), "", [&](const CanFrame& f) { own_handler.handle(f); });
  EXPECT_EQ(own_handler.counters().wrong_version_frames, 0U);
  ASSERT_EQ(own_out.size(), 1U);
  EXPECT_DOUBLE_EQ(own_out.messages()[0]->speed_mps, 3.0);
}

TEST_F(CandumpLog, EgoMotionIsSentWhenConfiguredAndRateLimited) {
  const auto file = write(
      "(1.000000) can0 0B4#03E8\n"
      "(1.005000) can0 0B4#03E8\n"  // 5 ms later: within the 20 ms interval, not sent
      "(1.030000) can0 0B4#07D0\n");
  CanConfig cfg;
  cfg.odometry.speed = SignalSpec{0x0B4, false, 0, 2, ByteOrder::kBigEndian, false, 0.01, 0.0};
  cfg.odometry.use_yaw_rate = false;
  cfg.send_ego_motion = true;
  CanFrameHandler handler(cfg, nullptr, "test");
  std::vector<CanFrame> sent;
  handler.set_sender([&](const CanFrame& f) {
    sent.push_back(f);
    return true;
  });
  read_candump_log(file, "", [&](const CanFrame& f) { handler.handle(f); });
  ASSERT_EQ(sent.size(), 2U);
  EgoMotionInput in;
  ASSERT_TRUE(decode_ego_motion(sent[1], in));
  EXPECT_NEAR(*in.velocity_mps, 20.0, 1e-9);
  EXPECT_EQ(handler.counters().ego_motion_sent, 2U);
}

TEST_F(CandumpLog, TheEgoMotionIntervalIsTheConfiguredOne) {
  // Speed frames every 10 ms for 100 ms: at most one ego-motion frame per interval is sent.
  std::string text;
  for (int k = 0; k <= 10; ++k) {
    char line[64];
    std::snprintf(line, sizeof line, "(%.6f) can0 0B4#03E8\n", 1.0 + 0.01 * k);
    text += line;
  }
  const auto file = write(text);
  const auto sent_with = [&](double interval_s) {
    CanConfig cfg;
    cfg.odometry.speed = SignalSpec{0x0B4, false, 0, 2, ByteOrder::kBigEndian, false, 0.01, 0.0};
    cfg.odometry.use_yaw_rate = false;
    cfg.send_ego_motion = true;
    cfg.ego_motion_min_interval_s = interval_s;
    CanFrameHandler handler(cfg, nullptr, "test");
    std::size_t sent = 0;
    handler.set_sender([&](const CanFrame&) {
      ++sent;
      return true;
    });
    read_candump_log(file, "", [&](const CanFrame& f) { handler.handle(f); });
    EXPECT_EQ(handler.counters().ego_motion_sent, sent);
    return sent;
  };
  EXPECT_EQ(sent_with(0.0), 11U);    // every frame
  EXPECT_EQ(sent_with(0.02), 6U);    // the default: 0, 20, …, 100 ms
  EXPECT_EQ(sent_with(0.045), 3U);   // 0, 50, 100 ms
  EXPECT_EQ(sent_with(1.0), 1U);
}

TEST_F(CandumpLog, TheLdmrsStatusFramesAreReadAtTheConfiguredBaseId) {
  // A scanner whose CAN base id (its parameter 0x1010) is 0x600 sends its error/warning frame at
  // 0x60F; the default base 0x500 reads it at 0x50F, which is then some other node's frame.
  const auto file = write(
      "(5.000000) can0 60F#0002000000000000\n"    // error1 bit 9
      "(5.010000) can0 50F#0000000000000000\n");  // all clear
  CanFrameHandler by_default(CanConfig{}, nullptr, "test");
  read_candump_log(file, "", [&](const CanFrame& f) { by_default.handle(f); });
  EXPECT_EQ(by_default.counters().ldmrs_status_frames, 0U);
  ASSERT_TRUE(by_default.last_ldmrs_status());
  EXPECT_FALSE(any_bit(*by_default.last_ldmrs_status()));
  CanConfig moved;
  moved.ldmrs_base_id = 0x600;
  CanFrameHandler at_600(moved, nullptr, "test");
  read_candump_log(file, "", [&](const CanFrame& f) { at_600.handle(f); });
  EXPECT_EQ(at_600.counters().ldmrs_status_frames, 1U);
  ASSERT_TRUE(at_600.last_ldmrs_status());
  EXPECT_TRUE(any_bit(*at_600.last_ldmrs_status()));
}

TEST_F(CandumpLog, MissingFileIsAnErrorNamingIt) {
  try {
    read_candump_log("/nonexistent/drive.log", "", [](const CanFrame&) {});
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/drive.log"), std::string::npos);
  }
}

TEST_F(CandumpLog, AFileWithNoCandumpLineIsAnErrorOneWithSomeIsNot) {
  const auto garbage = write("timestamp,id,data\n1.0,0x303,02012C\n2.0,0x306,02FC18\n");
  try {
    read_candump_log(garbage, "", [](const CanFrame&) {});
    FAIL() << "a CSV file is not a candump log";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(garbage.string()), std::string::npos) << what;
    EXPECT_NE(what.find("3 malformed; first at line 1"), std::string::npos) << what;
  }
  std::string mixed;
  for (int i = 0; i < 30; ++i) mixed += "junk line\n";
  mixed += "(5.000000) can0 303#02012C\n";
  const CandumpStats stats = read_candump_log(write(mixed), "", [](const CanFrame&) {});
  EXPECT_EQ(stats.malformed, 30U);
  EXPECT_EQ(stats.frames, 1U);
  // Frames of other interfaces only: parsed, not malformed, so no error.
  EXPECT_EQ(read_candump_log(write("(5.0) can1 303#02012C\n"), "can0", [](const CanFrame&) {}).other_interface, 1U);
}

CanFrame stamped(CanFrame f, std::int64_t us) {
  f.stamp = from_micros(us);
  return f;
}

TEST_F(CandumpLog, WriterLinesReadBackAsTheSameFrames) {
  const auto file = write("");
  std::vector<CanFrame> frames;
  frames.push_back(stamped(encode_ego_velocity(3.21), 1'436'509'052'249'713));
  CanFrame ext;
  ext.id = 0x18FEF100U;
  ext.extended = true;
  ext.len = 2;
  ext.data[0] = 0x01;
  ext.data[1] = 0xA2;
  frames.push_back(stamped(ext, 1'436'509'052'250'000));
  CanFrame rtr;
  rtr.id = 0x321;
  rtr.remote = true;
  frames.push_back(stamped(rtr, 1'436'509'052'250'001));
  CanFrame fd;
  fd.id = 0x7FF;
  fd.fd = true;
  fd.len = 12;
  for (std::uint8_t i = 0; i < 12; ++i) fd.data[i] = static_cast<std::uint8_t>(0xF0 + i);
  frames.push_back(stamped(fd, 1'436'509'053'000'000));
  {
    CandumpWriter w(file, "can0", 2);
    for (const CanFrame& f : frames) ASSERT_TRUE(w.write(f));
    ASSERT_TRUE(w.close());
    EXPECT_EQ(w.written(), frames.size());
    EXPECT_EQ(w.lost(), 0U);
  }
  std::vector<CanFrame> back;
  const CandumpStats stats = read_candump_log(file, "can0", [&](const CanFrame& f) { back.push_back(f); });
  EXPECT_EQ(stats.malformed, 0U);
  ASSERT_EQ(back.size(), frames.size());
  for (std::size_t i = 0; i < frames.size(); ++i) {
    EXPECT_EQ(back[i].stamp, frames[i].stamp) << i;
    EXPECT_EQ(back[i].id, frames[i].id) << i;
    EXPECT_EQ(back[i].extended, frames[i].extended) << i;
    EXPECT_EQ(back[i].remote, frames[i].remote) << i;
    EXPECT_EQ(back[i].fd, frames[i].fd) << i;
    ASSERT_EQ(back[i].len, frames[i].len) << i;
    for (std::size_t k = 0; k < frames[i].len; ++k) EXPECT_EQ(back[i].data[k], frames[i].data[k]) << i << " byte " << k;
  }
}

TEST_F(CandumpLog, WriterThatCannotCreateItsFileSaysWhichFile) {
  const auto not_a_folder = write("a plain file");
  const auto file = not_a_folder / "can" / "candump.log";
  try {
    CandumpWriter w(file, "can0");
    FAIL() << "created " << file;
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(file.string()), std::string::npos) << e.what();
  }
}

TEST_F(CandumpLog, OdometryFromCandumpIsWhatTheLiveDriverPublishes) {
  const auto file = write(
      "(5.000000) can0 303#02012C0000000000\n"   // 300 · 0.01 = 3 m/s (no yaw rate yet: nothing)
      "(5.010000) can0 306#02FC180000000000\n"   // -0.1 rad/s -> (3, -0.1) at 5.01 s
      "(5.020000) can0 303#zz\n"                 // malformed: counted and skipped
      "(5.030000) can1 303#0201F40000000000\n"); // 500 · 0.01 = 5 m/s, any interface -> (5, -0.1)
  const CandumpOdometry o = odometry_from_candump(file, CanConfig{});
  EXPECT_EQ(o.stats.frames, 3U);
  EXPECT_EQ(o.stats.malformed, 1U);
  ASSERT_EQ(o.odometry.size(), 2U);
  EXPECT_EQ(to_micros(o.odometry[0].stamp), 5'010'000);
  EXPECT_DOUBLE_EQ(o.odometry[0].speed_mps, 3.0);
  EXPECT_DOUBLE_EQ(o.odometry[0].yaw_rate_radps, -0.1);
  EXPECT_EQ(to_micros(o.odometry[1].stamp), 5'030'000);
  EXPECT_DOUBLE_EQ(o.odometry[1].speed_mps, 5.0);
  EXPECT_EQ(o.odometry[1].seq, 1U);
  EXPECT_THROW(odometry_from_candump("/nonexistent/candump.log", CanConfig{}), std::runtime_error);
}

TEST(SocketCan, MissingInterfaceIsAnErrorNamingIt) {
  try {
    SocketCan s("evicannope0");
    FAIL() << "opened a CAN interface that does not exist";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("'evicannope0' does not exist"), std::string::npos) << e.what();
  }
}

TEST(SocketCan, LiveVirtualBusRoundTrip) {
  if (if_nametoindex("vcan0") == 0) {
    GTEST_SKIP() << "needs a vcan0 interface (modprobe vcan; ip link add vcan0 type vcan; ip link set vcan0 up); "
                    "this kernel has no vcan module";
  }
  SocketCan tx("vcan0");
  SocketCan rx("vcan0");
  ASSERT_TRUE(tx.write(encode_ego_velocity(1.5)));
  CanFrame got;
  bool received = false;
  for (int i = 0; i < 50 && !received; ++i) received = rx.read(got, 100);
  ASSERT_TRUE(received);
  EgoMotionInput in;
  ASSERT_TRUE(decode_ego_motion(got, in));
  EXPECT_NEAR(*in.velocity_mps, 1.5, 1e-9);
  // The driver thread hands every frame to its tap (evigrid record's candump log) and decodes it.
  CanConfig cfg;
  cfg.interface = "vcan0";
  RecordingPublisher<Odometry> odo;
  SocketCanDriver driver(cfg, &odo);
  std::atomic<int> tapped{0};
  driver.set_frame_tap([&](const CanFrame&) { tapped.fetch_add(1); });
  driver.start();
  for (int i = 0; i < 20 && tapped.load() < 2; ++i) {
    tx.write(encode_ego_velocity(2.0));
    tx.write(encode_ego_yaw_rate(0.05));
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  driver.stop();
  EXPECT_GE(tapped.load(), 2);
  EXPECT_GE(odo.size(), 1U);
}

}  // namespace
}  // namespace evigrid::drivers::can
