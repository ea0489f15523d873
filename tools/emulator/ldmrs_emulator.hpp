// An LD-MRS emulator serving the binary protocol on TCP (127.0.0.1, port 0 = ephemeral in tests):
// it answers commands (status, a parameter table with the sensor's checks, start/stop, NTP clock),
// streams scans from a ScanSource at the configured rate while measuring, and injects faults on
// request. Used by the driver's integration tests and by `evigrid ldmrs-emulator`.
//
// Like the real sensor it serves one client at a time and keeps measuring (and its parameters) when
// a client goes away; a new emulator starts idle with default parameters.
#pragma once

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "drivers/ldmrs/protocol.hpp"
#include "drivers/ldmrs/tcp.hpp"
#include "tools/emulator/scan_source.hpp"

namespace evigrid::emulator {

/// Faults keyed on the emulator-wide scan count k = 1, 2, …: a fault with period P hits every scan
/// with k % P == 0 (P = 0: never). Deterministic, so tests can expect exact counts.
struct FaultPlan {
  int garbage_every = 0;            // junk bytes (never containing 0xAF) written before the scan
  std::size_t garbage_bytes = 61;
  int split_every = 0;              // the scan written in many small writes …
  std::size_t split_bytes = 7;      // … of this many bytes each
  int bad_size_every = 0;           // the scan's size field 10 bytes too large
  int bad_ticks_every = 0;          // the scan header says 1 angle tick per rotation (not 11520)
  int bad_start_time_every = 0;     // the scan header's start time is 0 (NTP epoch)
  bool wrong_parameter_index = false;  // Get Parameter replies name the next parameter's index
  int error_every = 0;              // an 0x2030 message with `error_bits` after the scan
  drivers::ldmrs::ErrorWarning error_bits{0x0100, 0x0000, 0x0000, 0x0020};  // APD under-temp, bad command
  int unknown_every = 0;            // a 46-byte vehicle-state message (0x2805) after the scan
  int drop_after = 0;               // close the connection after this many scans on it …
  int drop_count = 1;               // … at most this many times in all
};

struct EmulatorOptions {
  std::string bind_address = "127.0.0.1";
  std::uint16_t port = 0;               // 0: ephemeral (read port() after start())
  double rate_hz = 0.0;                 // 0: the scan frequency parameter (12.5 Hz by default)
  std::string scene = "room";
  std::filesystem::path log_dir;        // non-empty: stream this RobotCar log instead of the scene
  std::uint64_t scan_limit = 0;         // stop streaming after this many scans in all (0: no limit)
  std::int64_t sensor_clock_offset_us = 0;  // sensor clock minus host clock until an NTP set
  std::map<std::uint16_t, std::uint32_t> parameters;  // overrides of the default parameter table
  FaultPlan faults;
};

class LdmrsEmulator {
 public:
  explicit LdmrsEmulator(EmulatorOptions options);
  ~LdmrsEmulator();
  LdmrsEmulator(const LdmrsEmulator&) = delete;
  LdmrsEmulator& operator=(const LdmrsEmulator&) = delete;

  /// Binds and starts serving. Throws std::runtime_error when the address cannot be bound.
  void start();
  /// Closes the connection and the listener and joins. Idempotent.
  void stop();
  [[nodiscard]] std::uint16_t port() const { return port_; }

  // --- observation (thread-safe) ---
  [[nodiscard]] std::uint64_t scans_sent() const { return scans_sent_.load(); }
  [[nodiscard]] std::uint64_t connections() const { return connections_.load(); }
  [[nodiscard]] std::uint64_t writes() const { return writes_.load(); }
  [[nodiscard]] std::uint64_t error_messages_sent() const { return errors_sent_.load(); }
  [[nodiscard]] std::uint64_t drops_done() const { return drops_done_.load(); }
  [[nodiscard]] bool measuring() const { return measuring_.load(); }
  /// Command IDs in the order received (reply-less Reset included).
  [[nodiscard]] std::vector<std::uint16_t> commands() const;
  /// Set Parameter commands in order: (index, value), accepted or not.
  [[nodiscard]] std::vector<std::pair<std::uint16_t, std::uint32_t>> parameter_writes() const;
  [[nodiscard]] std::uint32_t parameter(std::uint16_t index) const;
  /// Sensor clock minus host clock now [us].
  [[nodiscard]] std::int64_t sensor_clock_offset_us() const { return clock_offset_us_.load(); }
  /// The points the emulator sends (or sent) as scan k (1-based), with the current field of view.
  void scan_points(std::uint64_t k, std::vector<drivers::ldmrs::WirePoint>& out) const;

 private:
  void run(const std::stop_token& st);
  void serve(const std::stop_token& st, const drivers::ldmrs::Socket& conn);
  /// Handles one command; appends its reply (if any) to `out`.
  void handle_command(const drivers::ldmrs::DecodedCommand& c, std::vector<std::uint8_t>& out);
  bool set_parameter(std::uint16_t index, std::uint32_t value);
  [[nodiscard]] Timestamp sensor_now() const;

  EmulatorOptions options_;
  std::unique_ptr<ScanSource> source_;
  std::uint16_t port_ = 0;
  drivers::ldmrs::Socket listener_;
  std::jthread thread_;

  mutable std::mutex mutex_;  // guards params_, commands_, writes_log_, pending_ntp_seconds_, source_
  std::map<std::uint16_t, std::uint32_t> params_;
  std::vector<std::uint16_t> commands_;
  std::vector<std::pair<std::uint16_t, std::uint32_t>> param_writes_;
  std::uint32_t pending_ntp_seconds_ = 0;

  std::atomic<bool> measuring_{false};
  std::atomic<std::int64_t> clock_offset_us_{0};
  std::atomic<std::uint64_t> scans_sent_{0};
  std::atomic<std::uint64_t> connections_{0};
  std::atomic<std::uint64_t> writes_{0};
  std::atomic<std::uint64_t> errors_sent_{0};
  std::atomic<std::uint64_t> drops_done_{0};
};

}  // namespace evigrid::emulator
