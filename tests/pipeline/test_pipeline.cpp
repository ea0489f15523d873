// The flow graph end to end with test stages: replay lossless and in strict time order, live drops
// counted, clean shutdown with frames in flight, stage stamps, bit-identical output for 1 and 2
// threads.
#include "pipeline/pipeline.hpp"

#include <atomic>
#include <chrono>
#include <cstring>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include "support.hpp"

namespace evigrid::pipeline {
namespace {

using namespace test;

PipelineParams small_params(Mode mode) {
  PipelineParams p;
  p.mode = mode;
  p.config.laser_slots = 4;
  p.config.stereo_slots = 3;
  p.config.ins_slots = 16;
  p.config.max_in_flight = 3;
  p.config.stereo_max_width = 64;
  p.config.stereo_max_height = 48;
  p.local_grid = GridGeometry{0.25, -5.0, -10.0, 80, 80, Frame::kVehicle};
  p.scanner_in_vehicle = pose_from_xyzrpy(1.0, 0.0, -0.5, 0.0, 0.0, 0.0);
  return p;
}

/// Keeps what a sink sees: seq order, stamps well formed, frames per unit.
class CheckingSink final : public FrameSink {
 public:
  void on_frame(const FrameUnit& u) override {
    seqs.push_back(u.seq);
    refs.push_back(to_micros(u.reference_stamp));
    laser_frames += u.has_laser ? 1 : 0;
    stereo_frames += u.has_stereo ? 1 : 0;
    const auto& s = u.stamps;
    auto ordered = [](const StageInterval& a) { return a.start <= a.end && a.ran(); };
    bool ok = ordered(s[Stage::kAssociate]) && ordered(s[Stage::kLaserGrid]) && ordered(s[Stage::kStereoModel]) &&
              ordered(s[Stage::kFusion]) && ordered(s[Stage::kMerge]) && ordered(s[Stage::kLifelong]);
    ok = ok && s[Stage::kAssociate].end <= s[Stage::kLaserGrid].start;
    ok = ok && s[Stage::kLaserGrid].end <= s[Stage::kFusion].start && s[Stage::kStereoModel].end <= s[Stage::kFusion].start;
    ok = ok && s[Stage::kFusion].end <= s[Stage::kMerge].start && s[Stage::kMerge].end <= s[Stage::kLifelong].start;
    ok = ok && s.first_published() <= s[Stage::kAssociate].end;
    if (u.has_stereo) ok = ok && ordered(s[Stage::kStereoPrep]) && s[Stage::kStereoPrep].end <= s[Stage::kStereoModel].start;
    if (!ok) ++bad_stamps;
    if (slow_us > 0) std::this_thread::sleep_for(std::chrono::microseconds(slow_us));
  }
  void on_finish() override { ++finished; }
  std::vector<std::uint64_t> seqs;
  std::vector<std::int64_t> refs;
  std::uint64_t laser_frames = 0, stereo_frames = 0, bad_stamps = 0, finished = 0;
  int slow_us = 0;
};

struct Rig {
  explicit Rig(Mode mode) : params(small_params(mode)) {
    stages.laser = &laser;
    stages.stereo = &stereo;
    stages.fusion = &fusion;
    stages.map = &map;
    stages.poses = &poses;
    stages.sinks = {&sink};
  }
  PipelineParams params;
  LinearPoses poses;
  PointLaser laser;
  MeanStereo stereo;
  PlainFusion fusion;
  SumMap map;
  CheckingSink sink;
  PipelineStages stages;
};

/// Replays the synthetic log through a pipeline, the driver on its own thread as in the tools.
void replay(Rig& rig, const SynthLog& log, PipelineCounters* counters = nullptr) {
  Pipeline p(rig.params, rig.stages);
  p.start();
  std::thread driver([&] {
    publish_synth_log(p.publishers(), log);
    p.end_of_input();
  });
  p.wait();
  driver.join();
  if (counters) *counters = p.counters();
}

TEST(PipelineGraph, ReplayIsLosslessAndStrictlyOrderedWithAProducerFasterThanTheGraph) {
  Rig rig(Mode::kReplay);
  rig.sink.slow_us = 2000;  // the serial end is the bottleneck: the driver must wait, not drop
  SynthLog log;
  log.duration_s = 3.0;
  PipelineCounters c;
  replay(rig, log, &c);
  const std::uint64_t n_laser = 38, n_stereo = 48;  // 12.5 Hz and 16 Hz over 3 s (first at 7 / 3 ms)
  EXPECT_EQ(c.streams.laser.published, n_laser);
  EXPECT_EQ(c.streams.stereo.published, n_stereo);
  EXPECT_EQ(c.streams.laser.dropped_oldest + c.streams.laser.dropped_no_slot, 0U);
  EXPECT_EQ(c.streams.stereo.dropped_oldest + c.streams.stereo.dropped_no_slot, 0U);
  // Every frame with a pose is in exactly one unit (the last ones after the last fix have none).
  EXPECT_EQ(rig.sink.laser_frames + c.streams.laser.skipped, n_laser);
  EXPECT_EQ(rig.sink.stereo_frames + c.streams.stereo.skipped, n_stereo);
  EXPECT_LE(c.streams.laser.skipped + c.streams.stereo.skipped, 2U);
  // Pairs: a laser scan and a stereo pair between the same two INS fixes (the partner has arrived
  // when the frame's pose becomes known): 12 of the 38 scans here.
  EXPECT_GE(c.pairs, 10U);
  ASSERT_EQ(rig.sink.seqs.size(), c.units);
  for (std::size_t i = 0; i < rig.sink.seqs.size(); ++i) ASSERT_EQ(rig.sink.seqs[i], i);
  for (std::size_t i = 1; i < rig.sink.refs.size(); ++i) ASSERT_LE(rig.sink.refs[i - 1], rig.sink.refs[i]);
  EXPECT_EQ(rig.map.order, rig.sink.seqs);
  EXPECT_EQ(rig.map.lifelong_calls, c.units);
  EXPECT_EQ(rig.sink.bad_stamps, 0U);
  EXPECT_EQ(rig.sink.finished, 1U);
}

TEST(PipelineGraph, LiveNeverBlocksTheDriverDropsTheOldestAndCountsEveryFrame) {
  Rig rig(Mode::kLive);
  rig.sink.slow_us = 20'000;  // far slower than the sensors
  Pipeline p(rig.params, rig.stages);
  p.start();
  SynthLog log;
  log.duration_s = 4.0;
  std::thread driver([&] {
    publish_synth_log(p.publishers(), log);  // unpaced: much faster than the graph
    p.end_of_input();
  });
  driver.join();  // returns although the graph is slow: live never waits for a slot
  p.wait();
  const PipelineCounters c = p.counters();
  const auto& l = c.streams.laser;
  const auto& s = c.streams.stereo;
  EXPECT_EQ(l.published + l.dropped_no_slot, 50U);  // every frame the driver made is accounted for
  EXPECT_EQ(s.published + s.dropped_no_slot, 64U);
  EXPECT_GT(l.dropped_oldest + l.dropped_no_slot + s.dropped_oldest + s.dropped_no_slot, 0U);
  EXPECT_EQ(rig.sink.laser_frames + l.dropped_oldest + l.skipped, l.published);
  EXPECT_EQ(rig.sink.stereo_frames + s.dropped_oldest + s.skipped, s.published);
  for (std::size_t i = 0; i < rig.sink.seqs.size(); ++i) ASSERT_EQ(rig.sink.seqs[i], i);
  EXPECT_EQ(rig.sink.bad_stamps, 0U);
}

TEST(PipelineGraph, StopFinishesFramesInFlightAndFlushesSinks) {
  Rig rig(Mode::kReplay);
  rig.sink.slow_us = 3000;
  Pipeline p(rig.params, rig.stages);
  p.start();
  std::atomic<bool> driver_saw_shutdown{false};
  SynthLog log;
  log.duration_s = 30.0;  // far longer than the test lets it run
  std::thread driver([&] {
    driver_saw_shutdown = !publish_synth_log(p.publishers(), log);
    p.end_of_input();
  });
  while (p.counters().units < 5) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  p.stop();  // as the SIGINT handler does
  driver.join();
  p.wait();
  EXPECT_TRUE(driver_saw_shutdown);
  const PipelineCounters c = p.counters();
  EXPECT_GE(c.units, 5U);
  // Everything published before the stop went through (or was skipped for want of a pose).
  EXPECT_EQ(rig.sink.laser_frames + c.streams.laser.skipped, c.streams.laser.published);
  EXPECT_EQ(rig.sink.stereo_frames + c.streams.stereo.skipped, c.streams.stereo.published);
  EXPECT_EQ(rig.sink.seqs.size(), c.units);
  EXPECT_EQ(rig.sink.finished, 1U);
}

TEST(PipelineGraph, DestructorWithoutWaitShutsDownCleanly) {
  Rig rig(Mode::kReplay);
  auto p = std::make_unique<Pipeline>(rig.params, rig.stages);
  p->start();
  SynthLog log;
  log.duration_s = 0.5;
  publish_synth_log(p->publishers(), log);  // fits in the pools only partly: must not hang
  p.reset();
  EXPECT_EQ(rig.sink.finished, 1U);
}

std::vector<float> replay_with_threads(int threads, std::vector<std::int64_t>* stamps) {
  tbb::global_control gc(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));
  Rig rig(Mode::kReplay);
  rig.params.config.stereo_concurrency = 0;  // unlimited
  rig.params.config.laser_concurrency = 0;
  rig.params.config.max_in_flight = 4;
  SynthLog log;
  log.duration_s = 3.0;
  replay(rig, log);
  *stamps = rig.map.stamps;
  return rig.map.world();
}

TEST(PipelineGraph, ReplayOutputIsBitIdenticalForOneAndTwoThreads) {
  std::vector<std::int64_t> s1, s2;
  const std::vector<float> w1 = replay_with_threads(1, &s1);
  const std::vector<float> w2 = replay_with_threads(2, &s2);
  ASSERT_EQ(w1.size(), w2.size());
  EXPECT_EQ(std::memcmp(w1.data(), w2.data(), w1.size() * sizeof(float)), 0);
  EXPECT_EQ(s1, s2);
  std::size_t touched = 0;
  for (float v : w1) touched += v != 0.0F ? 1 : 0;
  EXPECT_GT(touched, 100U) << "the comparison must be over a real map";
}

}  // namespace
}  // namespace evigrid::pipeline

namespace evigrid::pipeline {
namespace {

std::uint64_t pairs_with_tolerance(double ms) {
  Rig rig(Mode::kReplay);
  rig.params.config.pair_tolerance_ms = ms;
  SynthLog log;
  log.duration_s = 2.0;
  PipelineCounters c;
  replay(rig, log, &c);
  return c.pairs;
}

TEST(PipelineGraph, PairToleranceDecidesWhichFramesAreFusedAsPairs) {
  EXPECT_EQ(pairs_with_tolerance(0.0), 0U);  // laser and stereo stamps never coincide here
  const std::uint64_t p5 = pairs_with_tolerance(5.0);
  const std::uint64_t p25 = pairs_with_tolerance(25.0);
  EXPECT_GE(p25, 6U);  // 8 of the 25 scans share an INS interval with a stereo pair
  EXPECT_LT(p5, p25);
  // A partner must have arrived before the frame's own pose fix (20 ms here): beyond that, a
  // larger tolerance adds no pair, since nothing waits for a frame still to come.
  EXPECT_EQ(pairs_with_tolerance(40.0), p25);
}

TEST(PipelineGraph, LivePendingLimitBoundsHowManyFramesWaitAndSoTheDrops) {
  auto drops = [](std::size_t pending) {
    Rig rig(Mode::kLive);
    rig.params.config.live_max_pending = pending;
    rig.params.config.laser_slots = 16;
    rig.params.config.stereo_slots = 16;
    rig.params.config.ins_slots = 64;
    rig.sink.slow_us = 20'000;
    Pipeline p(rig.params, rig.stages);
    p.start();
    SynthLog log;
    log.duration_s = 2.0;
    publish_synth_log(p.publishers(), log);
    p.end_of_input();
    p.wait();
    return p.counters().streams.laser.dropped_oldest;
  };
  EXPECT_GT(drops(1), drops(12));
}

}  // namespace
}  // namespace evigrid::pipeline
