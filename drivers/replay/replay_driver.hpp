// The replay driver: every stream of a RobotCar log merged into one strictly time-ordered stream and
// published through the same SensorPublishers the live drivers use, on a driver thread.
//
// Order: by timestamp; equal timestamps by the fixed stream order odometry, INS, LD-MRS, stereo (the
// motion at a sensor's time is known before the frame that needs it), then by index within the
// stream. The order depends on the log alone, so two replays publish identical sequences.
// Odometry: the log's CAN recording (can/candump.log) decoded as the live CAN driver decodes the bus
// (ReplayOptions::can_odometry), or else the rows of vo/vo.csv turned into speed and yaw rate
// (vo_odometry.hpp, ReplayOptions::odometry_from_vo), published through the odometry publisher like
// CAN odometry on the vehicle. One source, never both: their samples would interleave.
// Unpaced: as fast as the consumer takes it — acquire() blocks in replay mode, nothing is dropped.
// Paced: a message is released at its recorded time offset from the first released one, divided by
// the speed factor (the slot is filled first, then published at its release time).
// A listed-but-missing or corrupt file is skipped (its slot discarded) and counted per stream.
#pragma once

#include <array>
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <optional>
#include <span>
#include <stop_token>
#include <thread>
#include <vector>

#include "drivers/replay/robotcar_reader.hpp"
#include "drivers/replay/vo_odometry.hpp"
#include "evigrid/publisher.hpp"
#include "evigrid/time.hpp"

namespace evigrid::drivers::replay {

/// The streams of a log (values index the counts; ties are broken by replay_rank()).
enum class ReplayStream : std::uint8_t { kIns = 0, kLdmrs = 1, kStereo = 2, kOdometry = 3 };
inline constexpr std::size_t kReplayStreamCount = 4;
/// Tie-breaking order at equal stamps: odometry, INS, LD-MRS, stereo.
constexpr int replay_rank(ReplayStream s) {
  switch (s) {
    case ReplayStream::kOdometry: return 0;
    case ReplayStream::kIns: return 1;
    case ReplayStream::kLdmrs: return 2;
    case ReplayStream::kStereo: return 3;
  }
  return 4;
}
const char* to_string(ReplayStream s);

struct ReplayOptions {
  bool paced = false;   // false: as fast as the consumer takes it
  double speed = 1.0;   // paced: recorded time / speed = wall time (> 0)
  std::optional<Timestamp> start;  // first stamp replayed (inclusive); none: the log's start
  std::optional<Timestamp> end;    // last stamp replayed (inclusive); none: the log's end
  /// Publish vo/vo.csv (when the log has it) as odometry through SensorPublishers::odometry.
  bool odometry_from_vo = true;
  /// The yaw-rate sign the odometry consumer expects (config poses.yaw_rate_left_positive).
  bool yaw_rate_left_positive = true;
  /// Odometry decoded from the log's CAN recording (replay_options(): can/candump.log with the
  /// `can` section's signals). When set it is replayed instead of vo/vo.csv: the vehicle's own
  /// odometry, as `evigrid run` gets it live.
  std::optional<std::vector<Odometry>> can_odometry;
};

/// Per-stream counts.
struct ReplayStreamCounts {
  std::uint64_t scheduled = 0;        // in the merged order (within the window, publisher present)
  std::uint64_t published = 0;
  std::uint64_t skipped_missing = 0;  // listed, file absent
  std::uint64_t skipped_bad = 0;      // file corrupt
};
struct ReplayCounts {
  std::array<ReplayStreamCounts, kReplayStreamCount> streams{};
  std::uint64_t processed = 0;  // items handled (published or skipped)
  bool stopped_early = false;   // stop requested or a publisher shut down
  bool odometry_from_can = false;  // the odometry stream is ReplayOptions::can_odometry, not vo.csv
  [[nodiscard]] const ReplayStreamCounts& operator[](ReplayStream s) const {
    return streams[static_cast<std::size_t>(s)];
  }
};

/// One entry of the merged order.
struct ReplayItem {
  Timestamp stamp;
  ReplayStream stream = ReplayStream::kIns;
  std::uint32_t index = 0;  // into the stream's list in the RobotcarLog
};

/// The merged, strictly ordered schedule of `log` within the window, for the streams in `which`;
/// the odometry stream's items are `odometry` (index into it).
std::vector<ReplayItem> merge_streams(const RobotcarLog& log, const ReplayOptions& options,
                                      std::array<bool, kReplayStreamCount> which = {true, true, true, true},
                                      std::span<const Odometry> odometry = {});

class ReplayDriver {
 public:
  /// `log` must outlive the driver and is used only by it while it runs. Null publishers: stream
  /// not replayed. Throws std::invalid_argument on a bad option (speed <= 0, end < start).
  ReplayDriver(RobotcarLog& log, SensorPublishers publishers, ReplayOptions options);
  ~ReplayDriver();  // stops and joins
  ReplayDriver(const ReplayDriver&) = delete;
  ReplayDriver& operator=(const ReplayDriver&) = delete;

  /// Runs the replay on a driver thread (std::jthread).
  void start();
  /// Asks the thread to stop (wakes a paced wait) and joins it. A blocking acquire() is released by
  /// the pipeline returning nullptr on shutdown.
  void stop();
  /// Waits until the thread has finished the log (or stopped).
  void join();
  [[nodiscard]] bool finished() const { return finished_.load(std::memory_order_acquire); }

  /// Synchronous API (tests, offline tools; not together with start()): handles the next item on
  /// the calling thread. False when the schedule is done or a publisher returned nullptr.
  bool step();
  /// Runs step() until the end or `stop` (what the thread runs).
  void run(std::stop_token stop = {});

  /// Thread-safe snapshot of the counts.
  [[nodiscard]] ReplayCounts counts() const;
  [[nodiscard]] std::size_t total() const { return schedule_.size(); }
  [[nodiscard]] std::size_t processed() const { return processed_.load(std::memory_order_relaxed); }
  /// Stamp of the last handled item (for progress displays); the schedule's first before that.
  [[nodiscard]] Timestamp current_stamp() const { return from_micros(current_us_.load(std::memory_order_relaxed)); }
  [[nodiscard]] const std::vector<ReplayItem>& schedule() const { return schedule_; }
  /// The odometry replayed (ReplayOptions::can_odometry, else vo/vo.csv; empty without either or
  /// with odometry_from_vo off) and the vo.csv rows refused by the conversion.
  [[nodiscard]] const std::vector<Odometry>& odometry() const { return odometry_.odometry; }
  [[nodiscard]] std::uint64_t vo_rows_skipped() const { return odometry_.skipped; }

 private:
  struct AtomicCounts {
    std::atomic<std::uint64_t> published{0};
    std::atomic<std::uint64_t> skipped_missing{0};
    std::atomic<std::uint64_t> skipped_bad{0};
  };
  enum class Outcome : std::uint8_t { kPublished, kMissing, kBad, kShutdown };
  template <class Msg, class Fill>
  Outcome publish_one(Publisher<Msg>* pub, const ReplayItem& item, Fill&& fill, std::stop_token& stop);
  bool wait_release(const ReplayItem& item, std::stop_token& stop);
  bool step_with(std::stop_token& stop);

  RobotcarLog& log_;
  SensorPublishers pubs_;
  ReplayOptions options_;  // can_odometry moved into odometry_
  VoOdometry odometry_;
  bool odometry_from_can_ = false;
  std::vector<ReplayItem> schedule_;
  std::array<std::uint64_t, kReplayStreamCount> scheduled_{};
  std::size_t next_ = 0;
  std::array<AtomicCounts, kReplayStreamCount> counts_;
  std::atomic<std::size_t> processed_{0};
  std::atomic<std::int64_t> current_us_{0};
  std::atomic<bool> finished_{false};
  std::atomic<bool> stopped_early_{false};
  std::optional<MonoTime> pace_origin_wall_;  // paced: wall time of the first release
  std::mutex wait_mutex_;
  std::condition_variable_any wait_cv_;
  std::jthread thread_;
};

}  // namespace evigrid::drivers::replay
