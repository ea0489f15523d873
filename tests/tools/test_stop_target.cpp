// The signal watcher's stop target (tools/run/stop_target.hpp): a stop request reaches the attached
// session only, and one in progress on another thread finishes before release() returns, so the
// session can be destroyed right after (the race TSan found with an atomic pointer).
#include "tools/run/stop_target.hpp"

#include <atomic>
#include <chrono>
#include <memory>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

namespace evigrid::cli {
namespace {

struct FakeSession {
  std::atomic<int> stops{0};
  std::atomic<bool> alive{true};
  std::atomic<int>* used_after_release = nullptr;
  void request_stop() {
    ++stops;
    std::this_thread::sleep_for(std::chrono::microseconds(200));  // widen the window
    if (!alive.load() && used_after_release != nullptr) ++*used_after_release;
  }
};

TEST(StopTarget, ReachesOnlyTheAttachedSession) {
  BasicStopTarget<FakeSession> target;
  target.request_stop();  // nothing attached: nothing happens
  FakeSession a;
  FakeSession b;
  {
    auto guard = target.attach(a);
    target.request_stop();
    guard.release();
    target.request_stop();  // released: a hears no more
    auto second = target.attach(b);
    target.request_stop();
  }
  target.request_stop();  // the guard went out of scope
  EXPECT_EQ(a.stops.load(), 1);
  EXPECT_EQ(b.stops.load(), 1);
}

TEST(StopTarget, ARequestInProgressFinishesBeforeReleaseReturns) {
  BasicStopTarget<FakeSession> target;
  std::atomic<bool> done{false};
  std::atomic<int> used_after_release{0};
  std::thread watcher([&] {
    while (!done.load()) target.request_stop();
  });
  // Sessions are marked dead instead of freed (kept until the end), so that a broken target shows
  // as a count rather than as undefined behaviour.
  std::vector<std::unique_ptr<FakeSession>> sessions;
  for (int i = 0; i < 200; ++i) {
    auto& s = sessions.emplace_back(std::make_unique<FakeSession>());
    s->used_after_release = &used_after_release;
    {
      auto guard = target.attach(*s);
      std::this_thread::sleep_for(std::chrono::microseconds(300));
    }
    // The guard is gone: no request may be inside s now, so destroying it here would be safe.
    s->alive = false;
  }
  done = true;
  watcher.join();
  int reached = 0;
  for (const auto& s : sessions) reached += s->stops.load() > 0 ? 1 : 0;
  EXPECT_EQ(used_after_release.load(), 0);
  EXPECT_GT(reached, 0) << "the watcher must have reached some sessions for the test to mean anything";
}

}  // namespace
}  // namespace evigrid::cli
