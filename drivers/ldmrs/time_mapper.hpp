// Maps LD-MRS scanner time to host time.
//
// Method: the scanner stamps each scan with its own (free-running or NTP-set) clock; the protocol has
// no transmit time (ldmrs-protocol.md §13.8). For every scan the host takes its receive time and
// forms the raw offset  o_k = t_host_receive,k − t_scan_end,k = (host − sensor clock) + d_k,  where
// d_k ≥ d_min is the transmission and buffering delay. The estimate is the minimum of o_k over the
// last `window` scans: the least-delayed scan bounds the true offset best, and network or scheduling
// jitter only ever adds delay, so it does not move the estimate. A sliding window lets the estimate
// follow clock drift. A clock jump (the sensor's clock set, or the host's stepped) resets the window:
// an offset more than `jump_threshold` below the estimate resets at once (a minimum cannot explain
// it); one more than `jump_threshold` above resets after `jump_confirm` such scans in a row (one late
// scan is only delay). Host time of a sensor time t is t + estimate (it carries d_min, a few hundred
// microseconds on a LAN, which we do not try to remove).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "evigrid/time.hpp"

namespace evigrid::drivers::ldmrs {

class TimeMapper {
 public:
  explicit TimeMapper(std::size_t window = 50, Micros jump_threshold = Micros{500000}, int jump_confirm = 3);
  /// Feeds one scan's end time (sensor clock) and its host receive time; returns the estimate.
  Micros update(Timestamp sensor_end, Timestamp host_receive);
  [[nodiscard]] Timestamp to_host(Timestamp sensor) const { return sensor + estimate_; }
  [[nodiscard]] Micros offset() const { return estimate_; }
  [[nodiscard]] bool valid() const { return count_ > 0; }
  /// Jumps detected (each reset the window).
  [[nodiscard]] std::uint64_t jumps() const { return jumps_; }
  /// Forgets the history (a new connection: the sensor clock may have been set).
  void reset();

 private:
  void restart(Micros raw);
  std::vector<Micros> ring_;  // allocated once
  std::size_t head_ = 0;
  std::size_t count_ = 0;
  Micros estimate_{0};
  Micros jump_threshold_;
  int jump_confirm_;
  int above_ = 0;
  std::uint64_t jumps_ = 0;
};

}  // namespace evigrid::drivers::ldmrs
