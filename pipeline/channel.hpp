// A stream's slot pool and its bounded SPSC rings: what a driver thread sees as Publisher<Msg>.
//
// Slots are allocated once at start-up (an init function reserves point capacity or allocates
// image buffers); only slot indices travel, through three boost::lockfree::spsc_queue rings, each
// with exactly one pushing and one popping thread:
//
//   data  : driver (publish)          -> pump (pop)            filled slots, in publish order
//   back  : serial end of the graph   -> driver (acquire)      slots whose frame is finished
//   spill : pump (drop / skip)        -> driver (acquire)      slots the pump gave up
//
// A slot the driver discards goes to a driver-private spare list, so no fourth pusher appears.
//
// Replay mode: acquire() waits until a slot comes back (lossless, the driver is paced by the graph).
// Live mode: acquire() never waits. The pump drains the data ring eagerly and, when it holds more
// unprocessed frames of a stream than allowed, gives the OLDEST back through the spill ring and
// counts it (dropped_oldest). Should the pump itself be starved so that no slot is free at all,
// acquire() hands out a driver-private scratch slot whose publish() is counted as dropped_no_slot
// (the newest frame is lost then: nothing else can be reclaimed without breaking SPSC).
// Shutdown: acquire() returns nullptr from then on; published slots still flow to the pump.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include <boost/lockfree/spsc_queue.hpp>

#include "evigrid/publisher.hpp"
#include "evigrid/time.hpp"
#include "pipeline/waker.hpp"

namespace evigrid::pipeline {

enum class Mode : std::uint8_t {
  kReplay,  // lossless: producers wait for slots
  kLive,    // never waits: the oldest unprocessed frame is dropped and counted
};

using SlotIndex = std::uint32_t;

/// Why the pump gives a slot back.
enum class Spill : std::uint8_t { kConsumed, kDropped, kSkipped };

/// Counters of one stream (a snapshot; each is exact, they are read without a common lock).
struct ChannelCounters {
  std::uint64_t published = 0;        // frames that entered the data ring
  std::uint64_t discarded = 0;        // acquired and given back unpublished by the driver
  std::uint64_t dropped_oldest = 0;   // live: unprocessed frames the pump dropped for newer ones
  std::uint64_t dropped_no_slot = 0;  // live: published while no slot was free (newest lost)
  std::uint64_t skipped = 0;          // the pump could not use them (no pose, ...), see the pump
};

template <class Msg>
class Channel final : public Publisher<Msg> {
 public:
  /// `slots` frames of this stream can be alive at once (filling, queued, in the graph).
  /// `pump_waker` is notified on every publish; `tickets` is shared by all channels of a pipeline
  /// so that the pump can restore the global publish order (deterministic in replay, where one
  /// driver thread publishes every stream). `init` prepares each slot once (start-up only).
  Channel(std::string name, std::size_t slots, Mode mode, Waker& pump_waker,
          std::atomic<std::uint64_t>& tickets, const std::function<void(Msg&)>& init = {})
      : name_(std::move(name)),
        mode_(mode),
        pump_waker_(pump_waker),
        tickets_counter_(tickets),
        slots_(slots + 1),  // + the driver-private scratch slot (live overload)
        tickets_(slots, 0),
        published_at_(slots),
        data_(slots),
        back_(slots),
        spill_(slots) {
    if (slots == 0 || slots > 65535) throw std::invalid_argument("channel " + name_ + ": slots must be in [1, 65535]");
    spare_.reserve(slots);
    for (auto& s : slots_) {
      if (init) init(s);
    }
    for (SlotIndex i = 0; i < slots; ++i) spill_.push(i);
  }
  Channel(const Channel&) = delete;
  Channel& operator=(const Channel&) = delete;

  // --- driver side (one thread) ----------------------------------------------------------------
  Msg* acquire() override {
    for (;;) {
      if (shutdown_.load(std::memory_order_acquire)) return nullptr;
      const std::uint32_t seen = driver_waker_.epoch();
      SlotIndex i = 0;
      if (!spare_.empty()) {
        i = spare_.back();
        spare_.pop_back();
        return &slots_[i];
      }
      if (spill_.pop(i) || back_.pop(i)) return &slots_[i];
      if (mode_ == Mode::kLive) return &slots_[scratch_index()];
      driver_waker_.wait(seen);
    }
  }

  void publish(Msg* msg) override {
    const SlotIndex i = index_of(msg);
    if (i == scratch_index()) {
      dropped_no_slot_.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    tickets_[i] = tickets_counter_.fetch_add(1, std::memory_order_relaxed);
    published_at_[i] = mono_now();
    data_.push(i);  // never full: the ring holds as many indices as there are slots
    published_.fetch_add(1, std::memory_order_relaxed);
    pump_waker_.notify();
  }

  void discard(Msg* msg) override {
    const SlotIndex i = index_of(msg);
    discarded_.fetch_add(1, std::memory_order_relaxed);
    if (i != scratch_index()) spare_.push_back(i);
  }

  // --- pump side (one thread) ------------------------------------------------------------------
  [[nodiscard]] bool has_data() const { return data_.read_available() > 0; }
  /// The publish ticket of the oldest queued frame; only when has_data().
  [[nodiscard]] std::uint64_t front_ticket() const { return tickets_[data_.front()]; }
  [[nodiscard]] SlotIndex pop() {
    SlotIndex i = 0;
    data_.pop(i);
    return i;
  }
  /// Gives a slot back from the pump: consumed there (INS, odometry), a live drop of an old
  /// frame for a newer one, or a frame it could not use (no pose).
  void spill(SlotIndex i, Spill why) {
    if (why == Spill::kDropped) dropped_oldest_.fetch_add(1, std::memory_order_relaxed);
    if (why == Spill::kSkipped) skipped_.fetch_add(1, std::memory_order_relaxed);
    spill_.push(i);
    driver_waker_.notify();
  }

  // --- serial end of the graph (one node, never concurrent with itself) ------------------------
  void recycle(SlotIndex i) {
    back_.push(i);
    driver_waker_.notify();
  }

  // --- any thread ------------------------------------------------------------------------------
  [[nodiscard]] Msg& at(SlotIndex i) { return slots_[i]; }
  [[nodiscard]] const Msg& at(SlotIndex i) const { return slots_[i]; }
  /// When the driver published slot i (the start of end-to-end latency).
  [[nodiscard]] MonoTime published_at(SlotIndex i) const { return published_at_[i]; }
  [[nodiscard]] std::size_t slots() const { return tickets_.size(); }
  [[nodiscard]] const std::string& name() const { return name_; }
  [[nodiscard]] Mode mode() const { return mode_; }
  /// From now on acquire() returns nullptr (also wakes a driver waiting for a slot).
  void shutdown() {
    shutdown_.store(true, std::memory_order_release);
    driver_waker_.notify();
  }
  [[nodiscard]] bool is_shut_down() const { return shutdown_.load(std::memory_order_acquire); }
  [[nodiscard]] ChannelCounters counters() const {
    return ChannelCounters{published_.load(std::memory_order_relaxed), discarded_.load(std::memory_order_relaxed),
                           dropped_oldest_.load(std::memory_order_relaxed),
                           dropped_no_slot_.load(std::memory_order_relaxed), skipped_.load(std::memory_order_relaxed)};
  }

 private:
  [[nodiscard]] SlotIndex scratch_index() const { return static_cast<SlotIndex>(tickets_.size()); }
  [[nodiscard]] SlotIndex index_of(const Msg* msg) const {
    const auto d = msg - slots_.data();
    if (d < 0 || static_cast<std::size_t>(d) >= slots_.size()) {
      throw std::logic_error("channel " + name_ + ": a message that is not one of its slots");
    }
    return static_cast<SlotIndex>(d);
  }

  using Ring = boost::lockfree::spsc_queue<SlotIndex>;
  std::string name_;
  Mode mode_;
  Waker& pump_waker_;
  Waker driver_waker_;
  std::atomic<std::uint64_t>& tickets_counter_;
  std::vector<Msg> slots_;
  std::vector<std::uint64_t> tickets_;
  std::vector<MonoTime> published_at_;
  std::vector<SlotIndex> spare_;  // driver-private
  Ring data_;
  Ring back_;
  Ring spill_;
  std::atomic<bool> shutdown_{false};
  std::atomic<std::uint64_t> published_{0};
  std::atomic<std::uint64_t> discarded_{0};
  std::atomic<std::uint64_t> dropped_oldest_{0};
  std::atomic<std::uint64_t> dropped_no_slot_{0};
  std::atomic<std::uint64_t> skipped_{0};
};

}  // namespace evigrid::pipeline
