// A wake-up signal between threads without a lock on the fast path: an epoch counter that a
// waiter reads before it looks for work and sleeps on (C++20 atomic wait) only if nothing changed.
#pragma once

#include <atomic>
#include <cstdint>

namespace evigrid::pipeline {

class Waker {
 public:
  /// Read before checking for work; pass to wait() if there was none.
  [[nodiscard]] std::uint32_t epoch() const { return epoch_.load(std::memory_order_acquire); }
  /// Sleeps until notify() has been called since `seen` was read (returns at once if it was).
  void wait(std::uint32_t seen) const { epoch_.wait(seen, std::memory_order_acquire); }
  void notify() {
    epoch_.fetch_add(1, std::memory_order_acq_rel);
    epoch_.notify_all();
  }

 private:
  std::atomic<std::uint32_t> epoch_{0};
};

}  // namespace evigrid::pipeline
