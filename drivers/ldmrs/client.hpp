// The LD-MRS Ethernet driver thread: connects to the sensor, runs the start-up sequence
// (ldmrs-protocol.md §10.6), streams scans into a Publisher<LaserScan>, maps sensor time to host time
// (time_mapper.hpp), reconnects with exponential backoff after a drop, and stops measuring on
// shutdown. Every fault is counted (readable with counters()) and logged with rate limiting.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <utility>

#include "drivers/common/driver_log.hpp"
#include "drivers/ldmrs/ldmrs_config.hpp"
#include "drivers/ldmrs/protocol.hpp"
#include "evigrid/publisher.hpp"

namespace evigrid::drivers::ldmrs {

/// A snapshot of the driver's counters.
struct ClientCounters {
  std::uint64_t connects = 0;            // successful TCP connections
  std::uint64_t reconnects = 0;          // connections after the first
  std::uint64_t connect_failures = 0;    // connection attempts that failed
  std::uint64_t connection_drops = 0;    // connections lost (closed by the peer, I/O error, timeout)
  std::uint64_t startup_failures = 0;    // start-up sequences that did not reach Start Measure
  std::uint64_t scans = 0;               // scans published
  std::uint64_t points = 0;              // points published
  std::uint64_t bytes_received = 0;
  std::uint64_t bytes_skipped = 0;       // resynchronisation
  std::uint64_t malformed = 0;           // implausible size fields and undecodable payloads
  std::uint64_t unknown_types = 0;       // messages skipped by size
  std::uint64_t error_messages = 0;      // 0x2030 messages
  std::uint64_t command_failures = 0;    // replies with +0x8000
  std::uint64_t reply_timeouts = 0;
  std::uint64_t unexpected_replies = 0;  // replies nobody waited for
  std::uint64_t scan_gaps = 0;           // scans missing by scan number
  std::uint64_t data_timeouts = 0;       // measuring but no scan for data_timeout_s
  std::uint64_t clock_jumps = 0;
  std::uint64_t publisher_refused = 0;   // acquire() returned nullptr
  std::uint64_t bad_scan_times = 0;      // start time after the end or > 0.5 s before it: stamped at the end
  std::uint64_t bad_tick_scale = 0;      // scans whose header gives other than 11520 ticks per rotation: discarded
  std::uint64_t scans_before_parameters = 0;  // scans before this sensor's beam tilt / upside-down were read: discarded
  std::array<std::uint64_t, kErrorWarningBits> bits{};  // per named error/warning bit
};

/// What the start-up sequence learnt from the sensor (valid once connected).
struct SensorInfo {
  StatusReply status;
  double beam_tilt_rad = 0.0;
  bool upside_down = false;
  bool upside_down_supported = false;
  std::int16_t start_angle_ticks = 0;  // as set
  std::int16_t end_angle_ticks = 0;
};

/// Angle ticks as the sensor accepts them (§13.11): 1/32 deg, even, start in [−1918, 1600], end in
/// [−1920, 1598]; an odd value moves one tick into the field of view.
std::int16_t start_angle_ticks(double deg);
std::int16_t end_angle_ticks(double deg);
/// 0x1102 value of a scan frequency: 12.5 -> 3200, 25 -> 6400, 50 -> 12800 (others: 0).
std::uint16_t frequency_param(double hz);

class LdmrsClient {
 public:
  using Clock = std::function<Timestamp()>;
  /// `host_clock` defaults to the system clock (tests inject one).
  LdmrsClient(LdmrsConfig config, Publisher<LaserScan>& out, Clock host_clock = {});
  ~LdmrsClient();
  LdmrsClient(const LdmrsClient&) = delete;
  LdmrsClient& operator=(const LdmrsClient&) = delete;

  /// Starts the driver thread.
  void start();
  /// Sends Stop Measure when connected, closes and joins. Idempotent.
  void stop();

  [[nodiscard]] ClientCounters counters() const;
  [[nodiscard]] bool measuring() const { return measuring_.load(); }
  [[nodiscard]] SensorInfo sensor_info() const;
  /// Current host-minus-sensor clock offset estimate.
  [[nodiscard]] Micros clock_offset() const { return Micros{clock_offset_us_.load()}; }

 private:
  class Session;
  void run(const std::stop_token& st);

  LdmrsConfig config_;
  Publisher<LaserScan>& out_;
  Clock clock_;
  std::uint64_t seq_ = 0;  // driver thread only
  std::jthread thread_;

  // Counters written by the driver thread, read by anyone.
  struct Atomics;
  std::unique_ptr<Atomics> c_;
  std::atomic<bool> measuring_{false};
  std::atomic<std::int64_t> clock_offset_us_{0};
  mutable std::mutex info_mutex_;
  SensorInfo info_;
  // The beam tilt and upside-down mode the last start-up read (driver thread only): a reconnect's
  // session converts with them until it has read them again, as the sensor may still be measuring.
  std::optional<std::pair<double, bool>> last_tilt_;
};

}  // namespace evigrid::drivers::ldmrs
