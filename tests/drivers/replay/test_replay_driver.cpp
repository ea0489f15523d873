// Replay driver: strict time order with the fixed tie order, determinism (a content hash over two
// replays), the window, per-stream counts of skips, lossless blocking under a slow consumer, pacing,
// stopping.
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>

#include <gtest/gtest.h>

#include "drivers/replay/replay_driver.hpp"
#include "tests/drivers/replay/log_fixture.hpp"

namespace evigrid::drivers::replay {
namespace {
namespace fs = std::filesystem;
using evigrid::testing::TempDir;

// --- content hashing (FNV-1a 64) ---------------------------------------------------------------------
struct Hasher {
  std::uint64_t h = 1469598103934665603ULL;
  void bytes(const void* p, std::size_t n) {
    const auto* c = static_cast<const unsigned char*>(p);
    for (std::size_t i = 0; i < n; ++i) h = (h ^ c[i]) * 1099511628211ULL;
  }
  template <class T>
  void value(const T& v) {
    bytes(&v, sizeof v);
  }
};

std::uint64_t content_hash(const LaserScan& s) {
  Hasher h;
  h.value(std::uint8_t{1});
  h.value(to_micros(s.stamp));
  h.value(s.seq);
  for (const LaserPoint& p : s.points) {
    h.value(p.x_m);
    h.value(p.y_m);
    h.value(p.z_m);
    h.value(p.layer);
  }
  return h.h;
}
std::uint64_t content_hash(const StereoPair& s) {
  Hasher h;
  h.value(std::uint8_t{2});
  h.value(to_micros(s.stamp));
  h.value(s.seq);
  for (const cv::Mat* m : {&s.left, &s.right}) {
    for (int r = 0; r < m->rows; ++r) h.bytes(m->ptr(r), static_cast<std::size_t>(m->cols));
  }
  return h.h;
}
std::uint64_t content_hash(const InsPose& p) {
  Hasher h;
  h.value(std::uint8_t{0});
  h.value(to_micros(p.stamp));
  h.value(p.seq);
  for (const double v : {p.northing_m, p.easting_m, p.down_m, p.roll_rad, p.pitch_rad, p.yaw_rad}) h.value(v);
  return h.h;
}

/// One record per published message, in publish order across all streams.
struct Published {
  ReplayStream stream;
  std::int64_t stamp_us;
  std::uint64_t hash;
};

struct SharedLog {
  std::mutex mutex;
  std::vector<Published> items;
};

/// A recording publisher that also appends to a log shared by all streams (to see the interleaving).
template <class Msg>
class SequencePublisher final : public Publisher<Msg> {
 public:
  SequencePublisher(SharedLog& log, ReplayStream s) : log_(log), stream_(s) {}
  Msg* acquire() override { return inner_.acquire(); }
  void publish(Msg* m) override {
    {
      std::lock_guard lock(log_.mutex);
      log_.items.push_back({stream_, to_micros(m->stamp), content_hash(*m)});
    }
    inner_.publish(m);
  }
  void discard(Msg* m) override { inner_.discard(m); }
  RecordingPublisher<Msg>& inner() { return inner_; }

 private:
  SharedLog& log_;
  ReplayStream stream_;
  RecordingPublisher<Msg> inner_;
};

struct Sinks {
  SharedLog log;
  SequencePublisher<InsPose> ins{log, ReplayStream::kIns};
  SequencePublisher<LaserScan> laser{log, ReplayStream::kLdmrs};
  SequencePublisher<StereoPair> stereo{log, ReplayStream::kStereo};
  SensorPublishers publishers() { return SensorPublishers{&laser, &stereo, &ins, nullptr}; }
  std::uint64_t hash() {
    Hasher h;
    for (const Published& p : log.items) h.value(p.hash);
    return h.h;
  }
};

std::uint64_t replay_hash(const fs::path& dir, std::size_t* count = nullptr) {
  RobotcarLog log = RobotcarLog::open(dir);
  Sinks sinks;
  ReplayDriver driver(log, sinks.publishers(), {});
  driver.start();
  driver.join();
  if (count != nullptr) *count = sinks.log.items.size();
  return sinks.hash();
}

TEST(ReplayDriver, MergesStreamsInStrictTimeOrderWithTheFixedTieOrder) {
  TempDir dir("replay_order");
  {
    record::RobotcarWriter w(dir.path);
    for (int k = 0; k < 3; ++k) w.write_ins(testing::fixture_ins(k));  // t0, +20, +40 ms
    w.write_stereo(from_micros(testing::kT0us + 20'000), testing::fixture_image(0, false), testing::fixture_image(0, true));
    w.write_stereo(from_micros(testing::kT0us + 30'000), testing::fixture_image(1, false), testing::fixture_image(1, true));
    w.write_ldmrs(from_micros(testing::kT0us + 20'000), testing::fixture_points(0));
    w.write_ldmrs(from_micros(testing::kT0us + 40'000), testing::fixture_points(1));
  }
  record::write_robotcar_calibration(dir.path);
  RobotcarLog log = RobotcarLog::open(dir.path);
  Sinks sinks;
  ReplayDriver driver(log, sinks.publishers(), {});
  while (driver.step()) {
  }
  const std::vector<std::pair<ReplayStream, std::int64_t>> expected = {
      {ReplayStream::kIns, 0},         {ReplayStream::kIns, 20'000},    {ReplayStream::kLdmrs, 20'000},
      {ReplayStream::kStereo, 20'000}, {ReplayStream::kStereo, 30'000}, {ReplayStream::kIns, 40'000},
      {ReplayStream::kLdmrs, 40'000}};
  ASSERT_EQ(sinks.log.items.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    EXPECT_EQ(sinks.log.items[i].stream, expected[i].first) << "item " << i;
    EXPECT_EQ(sinks.log.items[i].stamp_us - testing::kT0us, expected[i].second) << "item " << i;
  }
  EXPECT_TRUE(driver.finished());
  EXPECT_FALSE(driver.counts().stopped_early);
}

TEST(ReplayDriver, TwoReplaysOfOneLogPublishIdenticalSequences) {
  TempDir dir("replay_determinism");
  testing::write_fixture_log(dir.path);
  std::size_t n1 = 0;
  std::size_t n2 = 0;
  const std::uint64_t h1 = replay_hash(dir.path, &n1);
  const std::uint64_t h2 = replay_hash(dir.path, &n2);
  EXPECT_EQ(n1, 5U + 6U + 30U);
  EXPECT_EQ(n1, n2);
  EXPECT_EQ(h1, h2);
  // The hash covers content: one changed pixel changes it.
  RobotcarLog log = RobotcarLog::open(dir.path);
  cv::Mat img = testing::fixture_image(3, true);
  img.at<unsigned char>(5, 7) ^= 1U;
  record::RobotcarWriter(dir.path / "scratch").write_stereo(log.stereo_stamps()[3], img, img);
  fs::copy_file(dir.path / "scratch/stereo/right" / log.stereo_file(3, true).filename(), log.stereo_file(3, true),
                fs::copy_options::overwrite_existing);
  EXPECT_NE(replay_hash(dir.path), h1);
}

TEST(ReplayDriver, WindowLimitsWhatIsReplayed) {
  TempDir dir("replay_window");
  testing::write_fixture_log(dir.path);
  RobotcarLog log = RobotcarLog::open(dir.path);
  Sinks sinks;
  ReplayOptions opt;
  opt.start = from_micros(testing::fixture_scan_us(1));      // t0 + 90 ms
  opt.end = from_micros(testing::fixture_scan_us(3));        // t0 + 250 ms
  ReplayDriver driver(log, sinks.publishers(), opt);
  driver.run();
  const ReplayCounts c = driver.counts();
  EXPECT_EQ(c[ReplayStream::kLdmrs].published, 3U);   // scans 1, 2, 3
  EXPECT_EQ(c[ReplayStream::kStereo].published, 2U);  // t0+130, +192.5 ms
  EXPECT_EQ(c[ReplayStream::kIns].published, 8U);     // t0+100 … +240 ms
  for (const Published& p : sinks.log.items) {
    EXPECT_GE(p.stamp_us, testing::fixture_scan_us(1));
    EXPECT_LE(p.stamp_us, testing::fixture_scan_us(3));
  }
  EXPECT_EQ(sinks.laser.inner().messages().front()->seq, 1U);
}

TEST(ReplayDriver, CountsMissingAndBadFilesPerStreamAndDiscardsTheirSlots) {
  TempDir dir("replay_counts");
  testing::write_fixture_log(dir.path);
  {
    RobotcarLog probe = RobotcarLog::open(dir.path);
    fs::remove(probe.ldmrs_file(0));
    fs::remove(probe.stereo_file(5, false));
    testing::write_text(probe.ldmrs_file(2), "short");
  }
  RobotcarLog log = RobotcarLog::open(dir.path);
  Sinks sinks;
  ReplayDriver driver(log, sinks.publishers(), {});
  driver.start();
  driver.join();
  const ReplayCounts c = driver.counts();
  EXPECT_EQ(c[ReplayStream::kLdmrs].scheduled, 5U);
  EXPECT_EQ(c[ReplayStream::kLdmrs].published, 3U);
  EXPECT_EQ(c[ReplayStream::kLdmrs].skipped_missing, 1U);
  EXPECT_EQ(c[ReplayStream::kLdmrs].skipped_bad, 1U);
  EXPECT_EQ(c[ReplayStream::kStereo].published, 5U);
  EXPECT_EQ(c[ReplayStream::kStereo].skipped_missing, 1U);
  EXPECT_EQ(c[ReplayStream::kIns].published, 30U);
  EXPECT_EQ(sinks.laser.inner().discarded(), 2U);
  EXPECT_EQ(sinks.stereo.inner().discarded(), 1U);
  EXPECT_EQ(c.processed, driver.total());
}

/// A pool of `capacity` slots: acquire() blocks until the consumer gives one back; nullptr after
/// shutdown(). Like the pipeline in replay mode.
template <class Msg>
class BoundedPublisher final : public Publisher<Msg> {
 public:
  explicit BoundedPublisher(std::size_t capacity) : slots_(capacity) {
    for (Msg& m : slots_) free_.push_back(&m);
  }
  Msg* acquire() override {
    std::unique_lock lock(mutex_);
    cv_.wait(lock, [&] { return !free_.empty() || shutdown_; });
    if (shutdown_) return nullptr;
    Msg* m = free_.back();
    free_.pop_back();
    return m;
  }
  void publish(Msg* m) override {
    std::lock_guard lock(mutex_);
    ready_.push_back(m);
    cv_.notify_all();
  }
  void discard(Msg* m) override {
    std::lock_guard lock(mutex_);
    free_.push_back(m);
    cv_.notify_all();
  }
  /// Consumer side: waits for a published slot, records its stamp, gives it back. False on shutdown.
  bool consume_one(std::vector<std::int64_t>& stamps) {
    std::unique_lock lock(mutex_);
    if (!cv_.wait_for(lock, std::chrono::seconds(30), [&] { return !ready_.empty() || shutdown_; })) return false;
    if (ready_.empty()) return false;
    Msg* m = ready_.front();
    ready_.erase(ready_.begin());
    stamps.push_back(to_micros(m->stamp));
    free_.push_back(m);
    cv_.notify_all();
    return true;
  }
  void shutdown() {
    std::lock_guard lock(mutex_);
    shutdown_ = true;
    cv_.notify_all();
  }

 private:
  std::vector<Msg> slots_;
  std::vector<Msg*> free_;
  std::vector<Msg*> ready_;
  bool shutdown_ = false;
  std::mutex mutex_;
  std::condition_variable cv_;
};

TEST(ReplayDriver, BlocksOnASlowConsumerAndLosesNothing) {
  TempDir dir("replay_lossless");
  testing::write_fixture_log(dir.path, {.scans = 20, .pairs = 12, .ins_rows = 0});
  RobotcarLog log = RobotcarLog::open(dir.path);
  BoundedPublisher<LaserScan> laser(1);
  BoundedPublisher<StereoPair> stereo(2);
  ReplayDriver driver(log, SensorPublishers{&laser, &stereo, nullptr, nullptr}, {});
  std::vector<std::int64_t> laser_stamps, stereo_stamps;
  driver.start();
  std::jthread stereo_consumer([&] {
    for (int i = 0; i < 12; ++i) {
      if (!stereo.consume_one(stereo_stamps)) return;
    }
  });
  for (int i = 0; i < 20; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));  // slower than the reader
    ASSERT_TRUE(laser.consume_one(laser_stamps));
  }
  stereo_consumer.join();
  driver.join();
  ASSERT_EQ(laser_stamps.size(), 20U);
  ASSERT_EQ(stereo_stamps.size(), 12U);
  for (int k = 0; k < 20; ++k) EXPECT_EQ(laser_stamps[static_cast<std::size_t>(k)], testing::fixture_scan_us(k));
  EXPECT_EQ(driver.counts()[ReplayStream::kLdmrs].published, 20U);
  EXPECT_FALSE(driver.counts().stopped_early);
}

TEST(ReplayDriver, APublisherShuttingDownStopsTheReplay) {
  TempDir dir("replay_shutdown");
  testing::write_fixture_log(dir.path);
  RobotcarLog log = RobotcarLog::open(dir.path);
  BoundedPublisher<LaserScan> laser(1);
  ReplayDriver driver(log, SensorPublishers{&laser, nullptr, nullptr, nullptr}, {});
  driver.start();
  std::vector<std::int64_t> stamps;
  ASSERT_TRUE(laser.consume_one(stamps));
  laser.shutdown();  // the driver is blocked in acquire() or will be: it gets nullptr and stops
  driver.join();
  EXPECT_TRUE(driver.finished());
  EXPECT_TRUE(driver.counts().stopped_early);
  EXPECT_LT(driver.counts()[ReplayStream::kLdmrs].published, 5U);
}

TEST(ReplayDriver, PacedReplayTakesAtLeastTheRecordedSpanOverTheSpeed) {
  TempDir dir("replay_paced");
  testing::write_fixture_log(dir.path);  // INS spans 580 ms
  RobotcarLog log = RobotcarLog::open(dir.path);
  Sinks sinks;
  ReplayOptions opt;
  opt.paced = true;
  opt.speed = 4.0;
  ReplayDriver driver(log, sinks.publishers(), opt);
  const auto t0 = std::chrono::steady_clock::now();
  driver.start();
  driver.join();
  const auto elapsed = std::chrono::steady_clock::now() - t0;
  // A lower bound only (a loaded machine can only make it slower): 580 ms / 4 = 145 ms.
  EXPECT_GE(elapsed, std::chrono::milliseconds(140));
  EXPECT_EQ(sinks.log.items.size(), 41U);
  // Same sequence as unpaced.
  EXPECT_EQ(sinks.hash(), replay_hash(dir.path));
}

TEST(ReplayDriver, StopWakesAPacedWait) {
  TempDir dir("replay_stop");
  testing::write_fixture_log(dir.path);
  RobotcarLog log = RobotcarLog::open(dir.path);
  Sinks sinks;
  ReplayOptions opt;
  opt.paced = true;
  opt.speed = 1e-4;  // 580 ms of log would take 1.6 hours
  ReplayDriver driver(log, sinks.publishers(), opt);
  driver.start();
  while (driver.processed() < 1) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  driver.stop();  // returns without waiting for the next release
  EXPECT_TRUE(driver.finished());
  EXPECT_TRUE(driver.counts().stopped_early);
  EXPECT_LT(sinks.log.items.size(), 41U);
}

TEST(ReplayDriver, NullPublishersLeaveTheirStreamOutAndBadOptionsAreRefused) {
  TempDir dir("replay_null");
  testing::write_fixture_log(dir.path);
  RobotcarLog log = RobotcarLog::open(dir.path);
  RecordingPublisher<InsPose> ins;
  ReplayDriver driver(log, SensorPublishers{nullptr, nullptr, &ins, nullptr}, {});
  EXPECT_EQ(driver.total(), 30U);
  driver.run();
  EXPECT_EQ(ins.size(), 30U);
  ReplayOptions bad;
  bad.speed = 0.0;
  EXPECT_THROW(ReplayDriver(log, {}, bad), std::invalid_argument);
  ReplayOptions inverted;
  inverted.start = from_micros(testing::kT0us + 10);
  inverted.end = from_micros(testing::kT0us);
  EXPECT_THROW(ReplayDriver(log, {}, inverted), std::invalid_argument);
}

}  // namespace
}  // namespace evigrid::drivers::replay
