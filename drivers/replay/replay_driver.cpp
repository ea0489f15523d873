// Replay driver: merged schedule, pacing, publishing (see replay_driver.hpp).
#include "drivers/replay/replay_driver.hpp"

#include <algorithm>
#include <stdexcept>
#include <utility>

#include <spdlog/spdlog.h>

namespace evigrid::drivers::replay {

const char* to_string(ReplayStream s) {
  switch (s) {
    case ReplayStream::kIns: return "ins";
    case ReplayStream::kLdmrs: return "ldmrs";
    case ReplayStream::kStereo: return "stereo";
    case ReplayStream::kOdometry: return "odometry";
  }
  return "?";
}

std::vector<ReplayItem> merge_streams(const RobotcarLog& log, const ReplayOptions& options,
                                      std::array<bool, kReplayStreamCount> which,
                                      std::span<const Odometry> odometry) {
  std::vector<ReplayItem> items;
  const auto in_window = [&](Timestamp t) {
    return (!options.start || t >= *options.start) && (!options.end || t <= *options.end);
  };
  const auto add = [&](ReplayStream s, std::size_t i, Timestamp t) {
    if (in_window(t)) items.push_back(ReplayItem{t, s, static_cast<std::uint32_t>(i)});
  };
  if (which[0]) {
    for (std::size_t i = 0; i < log.ins().size(); ++i) add(ReplayStream::kIns, i, log.ins()[i].stamp);
  }
  if (which[1]) {
    for (std::size_t i = 0; i < log.ldmrs_stamps().size(); ++i) add(ReplayStream::kLdmrs, i, log.ldmrs_stamps()[i]);
  }
  if (which[2]) {
    for (std::size_t i = 0; i < log.stereo_stamps().size(); ++i) {
      add(ReplayStream::kStereo, i, log.stereo_stamps()[i]);
    }
  }
  if (which[3]) {
    for (std::size_t i = 0; i < odometry.size(); ++i) add(ReplayStream::kOdometry, i, odometry[i].stamp);
  }
  // Each stream is already strictly increasing (the reader guarantees it); the key is total.
  std::sort(items.begin(), items.end(), [](const ReplayItem& a, const ReplayItem& b) {
    if (a.stamp != b.stamp) return a.stamp < b.stamp;
    if (a.stream != b.stream) return replay_rank(a.stream) < replay_rank(b.stream);
    return a.index < b.index;
  });
  return items;
}

ReplayDriver::ReplayDriver(RobotcarLog& log, SensorPublishers publishers, ReplayOptions options)
    : log_(log), pubs_(publishers), options_(options) {
  if (!(options_.speed > 0.0)) throw std::invalid_argument("replay: speed must be > 0");
  if (options_.start && options_.end && *options_.end < *options_.start) {
    throw std::invalid_argument("replay: the end of the window is before its start");
  }
  const bool odo = pubs_.odometry != nullptr && (options_.can_odometry || options_.odometry_from_vo);
  odometry_from_can_ = odo && options_.can_odometry.has_value();
  if (odometry_from_can_) {
    odometry_.odometry = std::move(*options_.can_odometry);  // one copy of a long drive's samples
    options_.can_odometry.reset();
  } else if (odo) {
    odometry_ = odometry_from_vo(log_.vo(), options_.yaw_rate_left_positive);
  }
  if (odometry_.skipped > 0) {
    spdlog::warn("{}:{}: {} rows with source_timestamp <= destination_timestamp or a non-finite value not used as "
                 "odometry (the first at this line)",
                 (log_.folder() / robotcar::kVoCsv).string(), odometry_.first_skipped_line, odometry_.skipped);
  }
  schedule_ = merge_streams(log_, options_,
                            {pubs_.ins != nullptr, pubs_.laser != nullptr, pubs_.stereo != nullptr, odo},
                            odometry_.odometry);
  for (const ReplayItem& it : schedule_) ++scheduled_[static_cast<std::size_t>(it.stream)];
  if (!schedule_.empty()) current_us_.store(to_micros(schedule_.front().stamp), std::memory_order_relaxed);
}

ReplayDriver::~ReplayDriver() { stop(); }

void ReplayDriver::start() {
  if (thread_.joinable()) return;
  thread_ = std::jthread([this](std::stop_token st) { run(st); });
}

void ReplayDriver::stop() {
  if (!thread_.joinable()) return;
  thread_.request_stop();  // also wakes wait_cv_ through the stop_token
  thread_.join();
}

void ReplayDriver::join() {
  if (thread_.joinable()) thread_.join();
}

bool ReplayDriver::wait_release(const ReplayItem& item, std::stop_token& stop) {
  if (!options_.paced) return true;
  const MonoTime now = mono_now();
  if (!pace_origin_wall_) pace_origin_wall_ = now;
  const auto offset_us = static_cast<double>(to_micros(item.stamp) - to_micros(schedule_.front().stamp));
  const MonoTime release =
      *pace_origin_wall_ + std::chrono::duration_cast<MonoTime::duration>(
                               std::chrono::duration<double, std::micro>(offset_us / options_.speed));
  if (release <= now) return true;
  std::unique_lock lock(wait_mutex_);
  // Returns early only when a stop is requested (the predicate is never satisfied otherwise).
  wait_cv_.wait_until(lock, stop, release, [] { return false; });
  return !stop.stop_requested();
}

template <class Msg, class Fill>
ReplayDriver::Outcome ReplayDriver::publish_one(Publisher<Msg>* pub, const ReplayItem& item, Fill&& fill,
                                                std::stop_token& stop) {
  Msg* slot = pub->acquire();
  if (slot == nullptr) return Outcome::kShutdown;
  const ReadStatus status = fill(*slot);
  if (status != ReadStatus::kOk) {
    pub->discard(slot);
    return status == ReadStatus::kMissing ? Outcome::kMissing : Outcome::kBad;
  }
  if (!wait_release(item, stop)) {
    pub->discard(slot);
    return Outcome::kShutdown;
  }
  pub->publish(slot);
  return Outcome::kPublished;
}

bool ReplayDriver::step() {
  std::stop_token none;  // never stops: the synchronous caller decides when to stop calling
  return step_with(none);
}

bool ReplayDriver::step_with(std::stop_token& stop) {
  if (next_ >= schedule_.size() || stopped_early_.load(std::memory_order_relaxed)) {
    finished_.store(true, std::memory_order_release);
    return false;
  }
  const ReplayItem& item = schedule_[next_];
  Outcome out = Outcome::kShutdown;
  switch (item.stream) {
    case ReplayStream::kIns:
      out = publish_one(pubs_.ins, item,
                        [&](InsPose& m) {
                          m = log_.ins()[item.index];
                          return ReadStatus::kOk;
                        },
                        stop);
      break;
    case ReplayStream::kLdmrs:
      out = publish_one(pubs_.laser, item, [&](LaserScan& m) { return log_.read_ldmrs(item.index, m); }, stop);
      break;
    case ReplayStream::kStereo:
      out = publish_one(pubs_.stereo, item, [&](StereoPair& m) { return log_.read_stereo(item.index, m); }, stop);
      break;
    case ReplayStream::kOdometry:
      out = publish_one(pubs_.odometry, item,
                        [&](Odometry& m) {
                          m = odometry_.odometry[item.index];
                          return ReadStatus::kOk;
                        },
                        stop);
      break;
  }
  if (out == Outcome::kShutdown) {
    stopped_early_.store(true, std::memory_order_relaxed);
    finished_.store(true, std::memory_order_release);
    return false;
  }
  AtomicCounts& c = counts_[static_cast<std::size_t>(item.stream)];
  switch (out) {
    case Outcome::kPublished: c.published.fetch_add(1, std::memory_order_relaxed); break;
    case Outcome::kMissing: c.skipped_missing.fetch_add(1, std::memory_order_relaxed); break;
    case Outcome::kBad: c.skipped_bad.fetch_add(1, std::memory_order_relaxed); break;
    case Outcome::kShutdown: break;
  }
  current_us_.store(to_micros(item.stamp), std::memory_order_relaxed);
  ++next_;
  processed_.fetch_add(1, std::memory_order_relaxed);
  return true;
}

void ReplayDriver::run(std::stop_token stop) {
  while (!stop.stop_requested() && step_with(stop)) {
  }
  if (stop.stop_requested() && next_ < schedule_.size()) stopped_early_.store(true, std::memory_order_relaxed);
  finished_.store(true, std::memory_order_release);
}

ReplayCounts ReplayDriver::counts() const {
  ReplayCounts out;
  for (std::size_t s = 0; s < kReplayStreamCount; ++s) {
    out.streams[s].scheduled = scheduled_[s];
    out.streams[s].published = counts_[s].published.load(std::memory_order_relaxed);
    out.streams[s].skipped_missing = counts_[s].skipped_missing.load(std::memory_order_relaxed);
    out.streams[s].skipped_bad = counts_[s].skipped_bad.load(std::memory_order_relaxed);
  }
  out.processed = processed_.load(std::memory_order_relaxed);
  out.stopped_early = stopped_early_.load(std::memory_order_relaxed);
  out.odometry_from_can = odometry_from_can_;
  return out;
}

}  // namespace evigrid::drivers::replay
