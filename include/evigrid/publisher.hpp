// The only thing a driver knows of the pipeline: acquire a slot, fill it in place, publish it.
// The pipeline implements it with a slot pool and bounded SPSC rings; tests hand a driver a
// RecordingPublisher. Drivers never see rings or graphs.
#pragma once

#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>

#include "evigrid/messages.hpp"

namespace evigrid {

template <class Msg>
class Publisher {
 public:
  virtual ~Publisher() = default;
  /// A slot to fill. In replay mode it blocks until one is free; in live mode it never blocks
  /// (under overload the pipeline reclaims the oldest unprocessed slot and counts a drop).
  /// nullptr once the pipeline is shutting down: the driver stops.
  virtual Msg* acquire() = 0;
  /// Hands a filled slot to the pipeline. The driver must not touch it afterwards.
  virtual void publish(Msg* msg) = 0;
  /// Gives back an acquired slot unpublished (a frame that turned out bad).
  virtual void discard(Msg* msg) = 0;
};

/// The publishers a multi-stream source (replay) feeds. Any may be null: that stream is not wanted.
struct SensorPublishers {
  Publisher<LaserScan>* laser = nullptr;
  Publisher<StereoPair>* stereo = nullptr;
  Publisher<InsPose>* ins = nullptr;
  Publisher<Odometry>* odometry = nullptr;
};

/// Keeps every published message, in order. For tests and offline tools; allocates freely.
template <class Msg>
class RecordingPublisher final : public Publisher<Msg> {
 public:
  Msg* acquire() override {
    std::lock_guard lock(mutex_);
    pending_.push_back(std::make_unique<Msg>());
    return pending_.back().get();
  }
  void publish(Msg* msg) override {
    std::lock_guard lock(mutex_);
    published_.push_back(take(msg));
  }
  void discard(Msg* msg) override {
    std::lock_guard lock(mutex_);
    take(msg);
    ++discarded_;
  }
  /// Snapshot access; callers must not race with the driver (join it first or lock externally).
  const std::deque<std::unique_ptr<Msg>>& messages() const { return published_; }
  std::size_t size() const {
    std::lock_guard lock(mutex_);
    return published_.size();
  }
  std::uint64_t discarded() const {
    std::lock_guard lock(mutex_);
    return discarded_;
  }

 private:
  std::unique_ptr<Msg> take(Msg* msg) {
    for (auto it = pending_.begin(); it != pending_.end(); ++it) {
      if (it->get() == msg) {
        auto owned = std::move(*it);
        pending_.erase(it);
        return owned;
      }
    }
    return nullptr;
  }
  mutable std::mutex mutex_;
  std::deque<std::unique_ptr<Msg>> pending_;
  std::deque<std::unique_ptr<Msg>> published_;
  std::uint64_t discarded_ = 0;
};

}  // namespace evigrid
