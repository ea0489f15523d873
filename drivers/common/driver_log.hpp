// Fault counting and rate-limited logging for driver threads: on the hot path an expected fault
// (lost packet, corrupt record) is counted every time and logged at most once per interval.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <string_view>

namespace evigrid::drivers {

/// Counts events and says when one may be logged: the first, then at most one per interval.
class RateLimitedCounter {
 public:
  explicit RateLimitedCounter(std::chrono::milliseconds interval = std::chrono::seconds(1))
      : interval_ns_(std::chrono::duration_cast<std::chrono::nanoseconds>(interval).count()) {}
  /// Counts one event; true when the caller should log it now.
  bool tick();
  [[nodiscard]] std::uint64_t count() const { return count_.load(std::memory_order_relaxed); }

 private:
  std::int64_t interval_ns_;
  std::atomic<std::uint64_t> count_{0};
  std::atomic<std::int64_t> last_log_ns_{INT64_MIN};
};

/// Counts the fault and logs "<what> (<count> so far)" at warn level, rate limited.
void count_fault(RateLimitedCounter& counter, std::string_view source, std::string_view what);

}  // namespace evigrid::drivers
