// Waiting for SIGINT/SIGTERM (or a time limit) in a subcommand's main thread. block_stop_signals()
// must run before any thread starts, so every thread inherits the mask and the signal is taken
// only here, synchronously (no async-signal-safety concerns).
#pragma once

#include <signal.h>
#include <time.h>

#include <chrono>
#include <functional>

namespace evigrid::cli {

inline sigset_t stop_signals() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  return set;
}

inline void block_stop_signals() {
  const sigset_t set = stop_signals();
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
}

/// Returns when a stop signal arrives (true), when `limit` has passed (limit > 0), or when `done`
/// says so (false). Polls every 50 ms.
inline bool wait_for_stop_signal(std::chrono::duration<double> limit, const std::function<bool()>& done = {}) {
  const sigset_t set = stop_signals();
  const auto start = std::chrono::steady_clock::now();
  const timespec tick{0, 50'000'000};
  for (;;) {
    if (sigtimedwait(&set, nullptr, &tick) > 0) return true;
    if (done && done()) return false;
    if (limit.count() > 0 && std::chrono::steady_clock::now() - start >= limit) return false;
  }
}

}  // namespace evigrid::cli
