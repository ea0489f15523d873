// Slot pool + SPSC rings: bounded memory, replay lossless, live drops counted exactly, shutdown.
#include "pipeline/channel.hpp"

#include <atomic>
#include <chrono>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

namespace evigrid::pipeline {
namespace {

struct Msg {
  std::uint64_t value = 0;
  std::vector<int> payload;
};

TEST(Channel, SlotsArePreparedOnceAtStartUp) {
  Waker w;
  std::atomic<std::uint64_t> tickets{0};
  int inits = 0;
  Channel<Msg> ch("t", 3, Mode::kReplay, w, tickets, [&](Msg& m) {
    m.payload.reserve(100);
    ++inits;
  });
  EXPECT_EQ(inits, 4);  // 3 slots + the live scratch slot
  Msg* m = ch.acquire();
  ASSERT_NE(m, nullptr);
  EXPECT_GE(m->payload.capacity(), 100U);
}

TEST(Channel, ReplayProducerFasterThanConsumerLosesNothingAndStaysBounded) {
  Waker w;
  std::atomic<std::uint64_t> tickets{0};
  Channel<Msg> ch("t", 4, Mode::kReplay, w, tickets);
  constexpr std::uint64_t kN = 2000;
  std::thread producer([&] {
    for (std::uint64_t i = 0; i < kN; ++i) {
      Msg* m = ch.acquire();
      ASSERT_NE(m, nullptr);
      m->value = i;
      ch.publish(m);
    }
  });
  std::vector<std::uint64_t> got;
  std::vector<SlotIndex> held;
  std::size_t max_held = 0;
  while (got.size() < kN) {
    const std::uint32_t seen = w.epoch();
    if (!ch.has_data()) {
      w.wait(seen);
      continue;
    }
    const SlotIndex i = ch.pop();
    got.push_back(ch.at(i).value);
    held.push_back(i);
    max_held = std::max(max_held, held.size());
    if (held.size() == 3 || got.size() == kN) {  // a slow consumer: gives slots back in batches
      for (SlotIndex h : held) ch.recycle(h);
      held.clear();
    }
  }
  producer.join();
  for (std::uint64_t i = 0; i < kN; ++i) ASSERT_EQ(got[i], i);
  EXPECT_LE(max_held, 4U);
  const ChannelCounters c = ch.counters();
  EXPECT_EQ(c.published, kN);
  EXPECT_EQ(c.dropped_oldest + c.dropped_no_slot, 0U);
}

TEST(Channel, LiveAcquireNeverBlocksAndCountsEveryLostFrame) {
  Waker w;
  std::atomic<std::uint64_t> tickets{0};
  Channel<Msg> ch("t", 4, Mode::kLive, w, tickets);
  // Nobody consumes: the first 4 frames queue, the next 6 find no slot and are counted.
  for (std::uint64_t i = 0; i < 10; ++i) {
    Msg* m = ch.acquire();
    ASSERT_NE(m, nullptr);
    m->value = i;
    ch.publish(m);
  }
  ChannelCounters c = ch.counters();
  EXPECT_EQ(c.published, 4U);
  EXPECT_EQ(c.dropped_no_slot, 6U);
  // The consumer drops the two oldest for newer frames: they are counted as such and reused.
  const SlotIndex a = ch.pop();
  const SlotIndex b = ch.pop();
  EXPECT_EQ(ch.at(a).value, 0U);
  EXPECT_EQ(ch.at(b).value, 1U);
  ch.spill(a, Spill::kDropped);
  ch.spill(b, Spill::kDropped);
  for (int i = 0; i < 2; ++i) {
    Msg* m = ch.acquire();
    m->value = 100 + static_cast<std::uint64_t>(i);
    ch.publish(m);
  }
  c = ch.counters();
  EXPECT_EQ(c.published, 6U);
  EXPECT_EQ(c.dropped_oldest, 2U);
  EXPECT_EQ(c.dropped_no_slot, 6U);
  std::vector<std::uint64_t> rest;
  while (ch.has_data()) rest.push_back(ch.at(ch.pop()).value);
  EXPECT_EQ(rest, (std::vector<std::uint64_t>{2, 3, 100, 101}));
}

TEST(Channel, TicketsFollowPublishOrderAcrossChannels) {
  Waker w;
  std::atomic<std::uint64_t> tickets{0};
  Channel<Msg> a("a", 2, Mode::kReplay, w, tickets);
  Channel<Msg> b("b", 2, Mode::kReplay, w, tickets);
  a.publish(a.acquire());
  b.publish(b.acquire());
  a.publish(a.acquire());
  EXPECT_EQ(a.front_ticket(), 0U);
  EXPECT_EQ(b.front_ticket(), 1U);
  (void)a.pop();
  EXPECT_EQ(a.front_ticket(), 2U);
}

TEST(Channel, DiscardedSlotIsReusedAndCounted) {
  Waker w;
  std::atomic<std::uint64_t> tickets{0};
  Channel<Msg> ch("t", 1, Mode::kReplay, w, tickets);
  Msg* m = ch.acquire();
  ch.discard(m);
  EXPECT_EQ(ch.acquire(), m);  // the only slot: would block forever if discard had lost it
  EXPECT_EQ(ch.counters().discarded, 1U);
}

TEST(Channel, ShutdownWakesABlockedProducerWithNull) {
  Waker w;
  std::atomic<std::uint64_t> tickets{0};
  Channel<Msg> ch("t", 1, Mode::kReplay, w, tickets);
  ch.publish(ch.acquire());  // the only slot is now queued
  std::atomic<bool> returned{false};
  Msg* got = reinterpret_cast<Msg*>(1);
  std::thread producer([&] {
    got = ch.acquire();  // blocks: no slot
    returned = true;
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ch.shutdown();
  producer.join();
  EXPECT_TRUE(returned);
  EXPECT_EQ(got, nullptr);
  EXPECT_EQ(ch.acquire(), nullptr);
  EXPECT_TRUE(ch.has_data());  // what was published before shutdown is still there to finish
}

}  // namespace
}  // namespace evigrid::pipeline
