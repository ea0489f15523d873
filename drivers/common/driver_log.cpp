// Rate-limited fault logging shared by the driver threads.
#include "drivers/common/driver_log.hpp"

#include <spdlog/spdlog.h>

namespace evigrid::drivers {

bool RateLimitedCounter::tick() {
  count_.fetch_add(1, std::memory_order_relaxed);
  const std::int64_t now = std::chrono::duration_cast<std::chrono::nanoseconds>(
                               std::chrono::steady_clock::now().time_since_epoch())
                               .count();
  std::int64_t last = last_log_ns_.load(std::memory_order_relaxed);
  if (last != INT64_MIN && now - last < interval_ns_) return false;
  return last_log_ns_.compare_exchange_strong(last, now, std::memory_order_relaxed);
}

void count_fault(RateLimitedCounter& counter, std::string_view source, std::string_view what) {
  if (counter.tick()) {
    spdlog::warn("{}: {} ({} so far)", source, what, counter.count());
  }
}

}  // namespace evigrid::drivers
