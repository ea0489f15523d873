// LD-MRS client <-> emulator over loopback TCP: scans arrive complete and in order; every injected
// fault is survived and counted (exact counts where the plan makes them deterministic); a restarted
// emulator is reconnected to; the start-up sequence and shutdown behave as the reference says.
// No wall-clock assertions: every wait is a bounded poll with a generous limit.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <functional>
#include <numbers>
#include <memory>
#include <optional>
#include <sstream>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <spdlog/sinks/ostream_sink.h>
#include <spdlog/spdlog.h>

#include "drivers/ldmrs/client.hpp"
#include "drivers/ldmrs/tcp.hpp"
#include "evigrid/publisher.hpp"
#include "tools/emulator/ldmrs_emulator.hpp"

namespace evigrid::drivers::ldmrs {
namespace {

using emulator::EmulatorOptions;
using emulator::LdmrsEmulator;

bool wait_until(const std::function<bool()>& pred, std::chrono::seconds limit = std::chrono::seconds(60)) {
  const auto deadline = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < deadline) {
    if (pred()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return pred();
}

EmulatorOptions fast_emulator(std::uint64_t limit) {
  EmulatorOptions o;
  o.rate_hz = 100.0;  // faster than the sensor so that tests are short; the protocol is the same
  o.scan_limit = limit;
  return o;
}

LdmrsConfig client_config(std::uint16_t port) {
  LdmrsConfig c;
  c.host = "127.0.0.1";
  c.port = port;
  c.reply_timeout_s = 10.0;
  c.data_timeout_s = 60.0;  // scan_limit stops the stream; that must not look like a dead sensor
  c.backoff_initial_s = 0.05;
  c.backoff_max_s = 0.4;
  return c;
}

/// An emulator and a client connected to it, both started; the client publishes into `rec`.
/// `configure` adjusts the client's config (client_config of the emulator's port) before it starts.
struct Link {
  explicit Link(const EmulatorOptions& o, const std::function<void(LdmrsConfig&)>& configure = {}) : emu(o) {
    emu.start();
    LdmrsConfig c = client_config(emu.port());
    if (configure) configure(c);
    client.emplace(c, rec);
    client->start();
  }
  /// Waits (bounded, see wait_until) for `pred`, then stops the client. False on timeout.
  bool run_until(const std::function<bool()>& pred) {
    const bool ok = wait_until(pred);
    client->stop();
    return ok;
  }
  LdmrsEmulator emu;
  RecordingPublisher<LaserScan> rec;
  std::optional<LdmrsClient> client;
};

std::size_t scan_message_bytes(const LdmrsEmulator& emu, std::uint64_t k) {
  std::vector<WirePoint> pts;
  emu.scan_points(k, pts);
  return kHeaderSize + kScanHeaderSize + kScanPointSize * pts.size();
}

TEST(LdmrsClientEmulator, ScansArriveCompleteAndInOrder) {
  Link link(fast_emulator(30));
  ASSERT_TRUE(link.run_until([&] { return link.rec.size() >= 30; }));

  ASSERT_EQ(link.rec.messages().size(), 30U);
  std::vector<WirePoint> expected;
  for (std::size_t i = 0; i < 30; ++i) {
    const LaserScan& s = *link.rec.messages()[i];
    EXPECT_EQ(s.seq, i + 1);
    EXPECT_EQ(s.scan_number, i + 1);
    link.emu.scan_points(i + 1, expected);
    ASSERT_EQ(s.points.size(), expected.size());
    ASSERT_GT(expected.size(), 1000U);
    for (std::size_t j = 0; j < expected.size(); ++j) {
      const LaserPoint want = to_laser_point(expected[j], 0, kTicksPerRotation, {});
      ASSERT_FLOAT_EQ(s.points[j].x_m, want.x_m);
      ASSERT_FLOAT_EQ(s.points[j].y_m, want.y_m);
      ASSERT_FLOAT_EQ(s.points[j].z_m, want.z_m);
      ASSERT_EQ(s.points[j].layer, want.layer);
    }
    EXPECT_LE(s.start, s.stamp);
    EXPECT_LE(s.stamp, s.end);
    if (i > 0) {
      EXPECT_GT(s.stamp, link.rec.messages()[i - 1]->stamp);
    }
  }
  const ClientCounters c = link.client->counters();
  EXPECT_EQ(c.scans, 30U);
  EXPECT_EQ(c.connects, 1U);
  EXPECT_EQ(c.reconnects, 0U);
  EXPECT_EQ(c.bytes_skipped, 0U);
  EXPECT_EQ(c.malformed, 0U);
  EXPECT_EQ(c.scan_gaps, 0U);
  EXPECT_EQ(c.reply_timeouts, 0U);
  // Start-up (§10.6) in order, then Stop Measure on shutdown.
  const std::vector<std::uint16_t> expected_cmds = {
      command::kGetStatus,     command::kGetParameter,  command::kGetParameter, command::kSetNtpSeconds,
      command::kSetNtpFraction, command::kSetParameter,  command::kGetParameter, command::kSetParameter,
      command::kSetParameter,  command::kSetParameter,  command::kStartMeasure, command::kStopMeasure};
  EXPECT_EQ(link.emu.commands(), expected_cmds);
  EXPECT_FALSE(link.emu.measuring());
  EXPECT_EQ(link.emu.parameter(param::kDataOutputFlags), kOutputScansAndErrors);
  EXPECT_EQ(link.emu.parameter(param::kScanFrequency), kFrequency12_5Hz);
}

TEST(LdmrsClientEmulator, GarbageBetweenMessagesIsSkippedAndCountedExactly) {
  EmulatorOptions o = fast_emulator(30);
  o.faults.garbage_every = 5;
  o.faults.garbage_bytes = 61;
  Link link(o);
  ASSERT_TRUE(link.run_until([&] { return link.rec.size() >= 30; }));
  const ClientCounters c = link.client->counters();
  EXPECT_EQ(c.scans, 30U);
  EXPECT_EQ(c.bytes_skipped, 6U * 61U);
  EXPECT_EQ(c.malformed, 0U);
  EXPECT_EQ(c.scan_gaps, 0U);
}

TEST(LdmrsClientEmulator, MessagesSplitOverManySmallWritesAreReassembled) {
  EmulatorOptions o = fast_emulator(30);
  o.faults.split_every = 3;
  o.faults.split_bytes = 7;
  Link link(o);
  ASSERT_TRUE(link.run_until([&] { return link.rec.size() >= 30; }));
  const ClientCounters c = link.client->counters();
  EXPECT_EQ(c.scans, 30U);
  EXPECT_EQ(c.bytes_skipped, 0U);
  EXPECT_EQ(c.malformed, 0U);
  // Ten scans of ~17 kB in 7-byte writes.
  EXPECT_GT(link.emu.writes(), 10U * scan_message_bytes(link.emu, 3) / 7U);
  for (std::size_t i = 0; i < 30; ++i) EXPECT_EQ(link.rec.messages()[i]->scan_number, i + 1);
}

TEST(LdmrsClientEmulator, WrongSizeFieldDropsThatScanOnlyAndIsCounted) {
  EmulatorOptions o = fast_emulator(31);
  o.faults.bad_size_every = 10;
  Link link(o);
  ASSERT_TRUE(link.run_until([&] { return link.rec.size() >= 28; }));
  const ClientCounters c = link.client->counters();
  EXPECT_EQ(c.scans, 28U);
  EXPECT_EQ(c.malformed, 3U);
  EXPECT_EQ(c.scan_gaps, 3U);
  EXPECT_EQ(c.bytes_skipped,
            scan_message_bytes(link.emu, 10) + scan_message_bytes(link.emu, 20) + scan_message_bytes(link.emu, 30));
  EXPECT_EQ(link.rec.messages()[9]->scan_number, 11U);
}

TEST(LdmrsClientEmulator, ErrorMessagesAreCountedByNamedBit) {
  EmulatorOptions o = fast_emulator(20);
  o.faults.error_every = 4;
  Link link(o);
  ASSERT_TRUE(link.run_until([&] { return link.client->counters().error_messages >= 5 && link.rec.size() >= 20; }));
  const ClientCounters c = link.client->counters();
  EXPECT_EQ(c.error_messages, 5U);
  EXPECT_EQ(c.bits[8], 5U);  // error1.apd_under_temperature
  EXPECT_EQ(error_warning_bit_name(8), "error1.apd_under_temperature");
  EXPECT_EQ(c.bits[48 + 5], 5U);  // warning2.incorrect_command
  EXPECT_EQ(c.bits[9], 0U);
  EXPECT_EQ(c.scans, 20U);
}

TEST(LdmrsClientEmulator, ErrorOutputOffMeansNoErrorMessages) {
  EmulatorOptions o = fast_emulator(20);
  o.faults.error_every = 4;
  Link link(o, [](LdmrsConfig& cfg) {
    cfg.error_output = false;
  });
  ASSERT_TRUE(link.run_until([&] { return link.rec.size() >= 20; }));
  EXPECT_EQ(link.emu.parameter(param::kDataOutputFlags), 0xFFFEU);
  EXPECT_EQ(link.emu.error_messages_sent(), 0U);
  EXPECT_EQ(link.client->counters().error_messages, 0U);
}

TEST(LdmrsClientEmulator, UnknownTypesAreSkippedBySize) {
  EmulatorOptions o = fast_emulator(20);
  o.faults.unknown_every = 2;
  Link link(o);
  ASSERT_TRUE(link.run_until([&] { return link.client->counters().unknown_types >= 10 && link.rec.size() >= 20; }));
  const ClientCounters c = link.client->counters();
  EXPECT_EQ(c.unknown_types, 10U);
  EXPECT_EQ(c.scans, 20U);
  EXPECT_EQ(c.bytes_skipped, 0U);
}

TEST(LdmrsClientEmulator, DroppedConnectionIsReconnectedWithoutLosingScans) {
  EmulatorOptions o = fast_emulator(35);
  o.faults.drop_after = 10;
  o.faults.drop_count = 2;
  Link link(o);
  ASSERT_TRUE(link.run_until([&] { return link.rec.size() >= 35; }));
  const ClientCounters c = link.client->counters();
  EXPECT_EQ(link.emu.drops_done(), 2U);
  EXPECT_EQ(c.connects, 3U);
  EXPECT_EQ(c.reconnects, 2U);
  EXPECT_EQ(c.connection_drops, 2U);
  EXPECT_EQ(c.scans, 35U);
  // The emulator kept measuring across the drops, so scans were interleaved with the replies of
  // the second and third start-up; every scan still arrived, in order.
  for (std::size_t i = 0; i < 35; ++i) EXPECT_EQ(link.rec.messages()[i]->scan_number, i + 1);
  EXPECT_EQ(c.unexpected_replies, 0U);
}

TEST(LdmrsClientEmulator, ScansDuringAReconnectsStartUpKeepTheBeamTilt) {
  // A tilted 8-layer-style unit (beam tilt −0.01 rad) that keeps measuring across two drops: the
  // scans dispatched while the second and third start-up wait for their replies are converted
  // with the tilt the first start-up read, as every other scan (they were converted untilted).
  EmulatorOptions o = fast_emulator(35);
  o.parameters[param::kBeamTilt] = param_from_int16(-100);
  o.faults.drop_after = 10;
  o.faults.drop_count = 2;
  Link link(o);
  ASSERT_TRUE(link.run_until([&] { return link.rec.size() >= 35; }));
  ConversionParams tilted;
  tilted.beam_tilt_rad = -0.01;
  std::vector<WirePoint> expected;
  for (const auto& m : link.rec.messages()) {
    link.emu.scan_points(m->scan_number, expected);
    ASSERT_EQ(m->points.size(), expected.size());
    const LaserPoint want = to_laser_point(expected[0], m->scan_flags, kTicksPerRotation, tilted);
    ASSERT_FLOAT_EQ(m->points[0].z_m, want.z_m) << "scan " << m->scan_number;
  }
  EXPECT_EQ(link.client->counters().scans_before_parameters, 0U);
  EXPECT_EQ(link.client->counters().scans, 35U);
}

TEST(LdmrsClientEmulator, AScanHeaderWithAnotherTickScaleIsDiscardedAndCounted) {
  EmulatorOptions o = fast_emulator(12);
  o.faults.bad_ticks_every = 4;  // scans 4, 8, 12
  Link link(o);
  ASSERT_TRUE(link.run_until([&] { return link.client->counters().bad_tick_scale >= 3 && link.rec.size() >= 9; }));
  const ClientCounters c = link.client->counters();
  EXPECT_EQ(c.bad_tick_scale, 3U);
  EXPECT_EQ(c.scans, 9U);
  for (const auto& m : link.rec.messages()) EXPECT_NE(m->scan_number % 4, 0) << m->scan_number;
}

TEST(LdmrsClientEmulator, AScanWithACorruptStartTimeIsStampedAtItsEnd) {
  EmulatorOptions o = fast_emulator(10);
  o.faults.bad_start_time_every = 5;  // scans 5 and 10 start in 1900
  Link link(o);
  ASSERT_TRUE(link.run_until([&] { return link.rec.size() >= 10; }));
  EXPECT_EQ(link.client->counters().bad_scan_times, 2U);
  for (const auto& m : link.rec.messages()) {
    if (m->scan_number % 5 == 0) {
      EXPECT_EQ(m->start, m->end) << m->scan_number;
      EXPECT_EQ(m->stamp, m->end) << m->scan_number;
    } else {
      EXPECT_LT(m->start, m->end) << m->scan_number;
      EXPECT_LT(m->end - m->start, Micros{100000}) << m->scan_number;
    }
  }
}

TEST(LdmrsClientEmulator, RestartedEmulatorOnTheSamePortIsReconnectedTo) {
  auto first = std::make_unique<LdmrsEmulator>(fast_emulator(0));
  first->start();
  const std::uint16_t port = first->port();
  RecordingPublisher<LaserScan> rec;
  LdmrsClient client(client_config(port), rec);
  client.start();
  ASSERT_TRUE(wait_until([&] { return rec.size() >= 5; }));
  first->stop();  // killed: the connection and the listener go away
  first.reset();
  ASSERT_TRUE(wait_until([&] { return client.counters().connection_drops >= 1; }));
  EmulatorOptions o = fast_emulator(0);
  o.port = port;
  LdmrsEmulator second(o);
  second.start();
  ASSERT_EQ(second.port(), port);
  ASSERT_TRUE(wait_until([&] { return second.scans_sent() >= 5 && client.counters().scans >= rec.size() && rec.size() >= 10; }));
  ASSERT_TRUE(wait_until([&] { return client.measuring(); }));
  client.stop();
  const ClientCounters c = client.counters();
  EXPECT_GE(c.reconnects, 1U);
  EXPECT_EQ(second.connections(), 1U);
  EXPECT_FALSE(second.measuring());  // Stop Measure reached the new emulator
  // The new emulator counts from scan 1 again: the last scans came from it.
  EXPECT_LE(rec.messages().back()->scan_number, second.scans_sent());
}

TEST(LdmrsClientEmulator, NoDataWhileMeasuringTriggersReconnect) {
  Link link(fast_emulator(5), [](LdmrsConfig& cfg) {
    cfg.data_timeout_s = 0.3;
  });
  ASSERT_TRUE(link.run_until([&] { return link.client->counters().reconnects >= 1; }));
  EXPECT_GE(link.client->counters().data_timeouts, 1U);
  EXPECT_EQ(link.client->counters().scans, 5U);
}

TEST(LdmrsClientEmulator, AnglesAreSetInTheOrderThatKeepsStartAboveEnd) {
  // Moving the window down past the current end: the end must go first.
  EmulatorOptions o = fast_emulator(3);
  o.parameters[param::kStartAngle] = param_from_int16(1600);
  o.parameters[param::kEndAngle] = param_from_int16(800);
  Link link(o, [](LdmrsConfig& cfg) {
    cfg.start_angle_deg = 12.53;  // 401 ticks: odd, moved inward to 400
    cfg.end_angle_deg = -12.5;
  });
  ASSERT_TRUE(link.run_until([&] { return link.rec.size() >= 3; }));
  EXPECT_EQ(link.client->counters().startup_failures, 0U);
  EXPECT_EQ(int16_from_param(link.emu.parameter(param::kStartAngle)), 400);
  EXPECT_EQ(int16_from_param(link.emu.parameter(param::kEndAngle)), -400);
  std::vector<std::uint16_t> order;
  for (const auto& [index, value] : link.emu.parameter_writes()) {
    if (index == param::kStartAngle || index == param::kEndAngle) order.push_back(index);
  }
  EXPECT_EQ(order, (std::vector<std::uint16_t>{param::kEndAngle, param::kStartAngle}));
  // Points only inside the configured field of view.
  for (const LaserPoint& p : link.rec.messages()[0]->points) {
    EXPECT_LE(std::abs(std::atan2(-p.y_m, p.x_m)), 12.5 * 3.14159265 / 180.0 + 1e-4);
  }
}

TEST(LdmrsClientEmulator, AnglesMovingUpSetStartFirst) {
  EmulatorOptions o = fast_emulator(3);
  o.parameters[param::kStartAngle] = param_from_int16(-800);
  o.parameters[param::kEndAngle] = param_from_int16(-1600);
  Link link(o);  // default 50 .. -60 deg
  ASSERT_TRUE(link.run_until([&] { return link.rec.size() >= 3; }));
  std::vector<std::uint16_t> order;
  for (const auto& [index, value] : link.emu.parameter_writes()) {
    if (index == param::kStartAngle || index == param::kEndAngle) order.push_back(index);
  }
  EXPECT_EQ(order, (std::vector<std::uint16_t>{param::kStartAngle, param::kEndAngle}));
  EXPECT_EQ(int16_from_param(link.emu.parameter(param::kStartAngle)), 1600);
  EXPECT_EQ(int16_from_param(link.emu.parameter(param::kEndAngle)), -1920);
}

TEST(LdmrsClientEmulator, ScanFrequencyIsConfigured) {
  Link link(fast_emulator(3), [](LdmrsConfig& cfg) {
    cfg.scan_frequency_hz = 50.0;
  });
  ASSERT_TRUE(link.run_until([&] { return link.rec.size() >= 3; }));
  EXPECT_EQ(link.emu.parameter(param::kScanFrequency), kFrequency50Hz);
  // 0.5 deg steps at 50 Hz: half the points of 12.5 Hz.
  EXPECT_EQ(link.rec.messages()[0]->points.size(), 4U * (3520U / 16U + 1U));
}

TEST(LdmrsClientEmulator, UnsupportedUpsideDownParameterIsAFailedReplyNotAFailedStartup) {
  Link link(fast_emulator(2));
  ASSERT_TRUE(link.run_until([&] { return link.rec.size() >= 2; }));
  EXPECT_EQ(link.client->counters().command_failures, 1U);  // Get Parameter 0x1109 -> 0x8011
  EXPECT_EQ(link.client->counters().startup_failures, 0U);
  EXPECT_FALSE(link.client->sensor_info().upside_down_supported);

  EmulatorOptions o = fast_emulator(2);
  o.parameters[param::kUpsideDown] = 1;
  o.parameters[param::kBeamTilt] = param_from_int16(-100);
  LdmrsEmulator emu2(o);
  emu2.start();
  RecordingPublisher<LaserScan> rec2;
  LdmrsClient client2(client_config(emu2.port()), rec2);
  client2.start();
  ASSERT_TRUE(wait_until([&] { return rec2.size() >= 2; }));
  client2.stop();
  EXPECT_EQ(client2.counters().command_failures, 0U);
  EXPECT_TRUE(client2.sensor_info().upside_down_supported);
  EXPECT_TRUE(client2.sensor_info().upside_down);
  EXPECT_NEAR(client2.sensor_info().beam_tilt_rad, -0.01, 1e-12);
  // The tilt moves the points: same wire data, different z. Compared on the last scans, which
  // surely follow the start-up sequence that read the tilt.
  EXPECT_NE(link.rec.messages().back()->points[0].z_m, rec2.messages().back()->points[0].z_m);
}

TEST(LdmrsClientEmulator, ReadBeamTiltOffSkipsTheParameterAndLeavesPointsUntilted) {
  EmulatorOptions o = fast_emulator(3);
  o.parameters[param::kBeamTilt] = param_from_int16(-100);
  Link link(o, [](LdmrsConfig& cfg) {
    cfg.read_beam_tilt = false;
  });
  ASSERT_TRUE(link.run_until([&] { return link.rec.size() >= 3; }));
  EXPECT_EQ(link.client->sensor_info().beam_tilt_rad, 0.0);
  // Of the three Get Parameter of the default start-up (beam tilt, upside down, current angles)
  // only the angles' remains.
  const std::vector<std::uint16_t> cmds = link.emu.commands();
  EXPECT_EQ(std::count(cmds.begin(), cmds.end(), command::kGetParameter), 1);
  std::vector<WirePoint> expected;
  const LaserScan& s = *link.rec.messages().back();
  link.emu.scan_points(s.scan_number, expected);
  ASSERT_EQ(s.points.size(), expected.size());
  const LaserPoint want = to_laser_point(expected[0], 0, kTicksPerRotation, {});
  EXPECT_FLOAT_EQ(s.points[0].z_m, want.z_m);
}

TEST(LdmrsClientEmulator, AParameterReplyNamingAnotherParameterIsNotTakenAndIsCounted) {
  // The beam tilt is set, but every Get Parameter reply names the next index: the beam tilt and
  // the current end angle are not taken, both replies are counted as malformed, and the start-up
  // still reaches Start Measure with the defaults. (The emulator holds no upside-down parameter:
  // that reply fails, as old firmware's does, and is not a fault.)
  EmulatorOptions o = fast_emulator(3);
  o.parameters[param::kBeamTilt] = param_from_int16(-100);
  o.faults.wrong_parameter_index = true;
  Link link(o);
  ASSERT_TRUE(link.run_until([&] { return link.rec.size() >= 3; }));
  EXPECT_EQ(link.client->sensor_info().beam_tilt_rad, 0.0);
  EXPECT_FALSE(link.client->sensor_info().upside_down_supported);
  EXPECT_EQ(link.client->counters().malformed, 2U);
}

TEST(LdmrsClientEmulator, MountingMovesPointsIntoTheVehicleFrame) {
  Link link(fast_emulator(3), [](LdmrsConfig& cfg) {
    cfg.mounting.enabled = true;
    cfg.mounting.x_m = 1.5;
    cfg.mounting.z_m = -1.0;
    cfg.mounting.yaw_rad = std::numbers::pi / 2;  // scanner looking left
  });
  ASSERT_TRUE(link.run_until([&] { return link.rec.size() >= 3; }));
  const LaserScan& s = *link.rec.messages().back();
  std::vector<WirePoint> expected;
  link.emu.scan_points(s.scan_number, expected);
  ASSERT_EQ(s.points.size(), expected.size());
  ASSERT_GT(expected.size(), 100U);
  for (std::size_t j = 0; j < expected.size(); j += 97) {
    const LaserPoint p = to_laser_point(expected[j], 0, kTicksPerRotation, {});  // scanner frame
    // Rz(90°): (x, y, z) -> (-y, x, z), then the translation.
    EXPECT_NEAR(s.points[j].x_m, 1.5 - p.y_m, 1e-4);
    EXPECT_NEAR(s.points[j].y_m, p.x_m, 1e-4);
    EXPECT_NEAR(s.points[j].z_m, p.z_m - 1.0, 1e-4);
  }
}

TEST(LdmrsClientEmulator, SensorClockIsMappedToHostTime) {
  // The sensor's clock is 1000 s ahead and not set by the driver: the mapping removes it.
  EmulatorOptions o = fast_emulator(10);
  o.sensor_clock_offset_us = 1'000'000'000;
  Link link(o, [](LdmrsConfig& cfg) {
    cfg.sync_clock = false;
  });
  ASSERT_TRUE(link.run_until([&] { return link.rec.size() >= 10; }));
  EXPECT_EQ(link.emu.sensor_clock_offset_us(), 1'000'000'000);
  EXPECT_NEAR(static_cast<double>(link.client->clock_offset().count()), -1e9, 30e6);
  const auto now = std::chrono::time_point_cast<Micros>(std::chrono::system_clock::now());
  EXPECT_LT(std::abs((now - link.rec.messages().back()->stamp).count()), 60'000'000);

  // With sync_clock the driver sets the sensor's clock to host time at start-up.
  LdmrsEmulator emu2(o);
  emu2.start();
  RecordingPublisher<LaserScan> rec2;
  LdmrsClient client2(client_config(emu2.port()), rec2);
  client2.start();
  ASSERT_TRUE(wait_until([&] { return rec2.size() >= 3; }));
  client2.stop();
  EXPECT_LT(std::abs(emu2.sensor_clock_offset_us()), 30'000'000);
  EXPECT_LT(std::abs(client2.clock_offset().count()), 30'000'000);
}

TEST(LdmrsClientEmulator, ASensorThatDoesNotAnswerIsGivenUpAfterTheConnectTimeout) {
  // A listener whose accept queue is full (backlog 0, one connection waiting) drops further SYNs:
  // to a connecting client it is a sensor that does not answer, as a powered-down one on the LAN.
  const int listener = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  ASSERT_GE(listener, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(::bind(listener, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  ASSERT_EQ(::listen(listener, 0), 0);
  socklen_t len = sizeof addr;
  ASSERT_EQ(::getsockname(listener, reinterpret_cast<sockaddr*>(&addr), &len), 0);
  const std::uint16_t port = ntohs(addr.sin_port);
  using std::chrono::milliseconds;
  std::string error;
  const Socket waiting = connect_tcp("127.0.0.1", port, milliseconds(2000), error);  // fills the queue
  ASSERT_TRUE(waiting.valid()) << error;
  for (const int ms : {150, 400}) {
    error.clear();
    const Socket s = connect_tcp("127.0.0.1", port, milliseconds(ms), error);
    EXPECT_FALSE(s.valid());
    EXPECT_EQ(error, "connect: no answer within " + std::string(ms == 150 ? "0.15" : "0.4") + " s");
  }
  // The client takes ldmrs.connect_timeout_s for it, says so, counts the failures and keeps trying.
  std::ostringstream said;
  const std::shared_ptr<spdlog::logger> previous = spdlog::default_logger();
  spdlog::set_default_logger(
      std::make_shared<spdlog::logger>("captured", std::make_shared<spdlog::sinks::ostream_sink_mt>(said)));
  RecordingPublisher<LaserScan> rec;
  LdmrsConfig cfg = client_config(port);
  cfg.connect_timeout_s = 0.1;
  LdmrsClient client(cfg, rec);
  client.start();
  EXPECT_TRUE(wait_until([&] { return client.counters().connect_failures >= 2; }));
  client.stop();
  spdlog::set_default_logger(previous);
  EXPECT_EQ(client.counters().connects, 0U);
  EXPECT_NE(said.str().find("cannot connect: connect: no answer within 0.1 s"), std::string::npos) << said.str();
  ::close(listener);
}

TEST(LdmrsClientEmulator, UnreachableSensorIsRetriedWithBackoffAndStopsCleanly) {
  std::uint16_t port = 0;
  {
    Socket probe = listen_tcp("127.0.0.1", 0, port);  // a port nobody listens on once closed
  }
  RecordingPublisher<LaserScan> rec;
  LdmrsClient client(client_config(port), rec);
  client.start();
  ASSERT_TRUE(wait_until([&] { return client.counters().connect_failures >= 3; }));
  client.stop();
  EXPECT_EQ(client.counters().connects, 0U);
  EXPECT_FALSE(client.measuring());
}

}  // namespace
}  // namespace evigrid::drivers::ldmrs
