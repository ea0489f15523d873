// GigE Vision stereo driver against real GigE Vision peers on loopback: Aravis' in-process fake
// cameras serving chosen images through the fill-pattern callback, and arv-fake-gv-camera-0.8
// processes (with packet loss, killed and restarted). Each camera test runs in a private network
// namespace (gige_test_support.hpp). Waits are bounded; nothing asserts on wall-clock durations.
#include <arv.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "drivers/gige/pairing.hpp"
#include "drivers/gige/stereo_driver.hpp"
#include "evigrid/publisher.hpp"
#include "tests/drivers/gige/gige_test_support.hpp"

namespace evigrid::drivers::gige {
namespace {

using evigrid::testing::FakeCamera;
using evigrid::testing::random_texture;
using evigrid::testing::wait_for;
using std::chrono::seconds;

constexpr int kDisparityPx = 16;

/// The right image of a fronto-parallel plane at disparity kDisparityPx: right(x) = left(x + d).
cv::Mat shifted(const cv::Mat& left) {
  cv::Mat right(left.size(), CV_8UC1, cv::Scalar(0));
  left.colRange(kDisparityPx, left.cols).copyTo(right.colRange(0, left.cols - kDisparityPx));
  return right;
}

/// Rows 1.. of `got` equal rows 1.. of `expected` (row 0 carries the frame's stamp).
bool pixels_equal(const cv::Mat& got, const cv::Mat& expected) {
  if (got.size() != expected.size() || got.type() != expected.type()) return false;
  return cv::countNonZero(got.rowRange(1, got.rows) != expected.rowRange(1, expected.rows)) == 0;
}

CameraConfig two_camera_config() {
  CameraConfig cfg;
  cfg.left = "127.0.0.1";
  cfg.right = "127.0.0.2";
  cfg.frame_rate_hz = 25.0;
  cfg.stream_buffers = 4;
  cfg.frame_timeout_ms = 1500;
  return cfg;
}

std::uint64_t min_step_ns(const RecordingPublisher<StereoPair>& pub) {
  std::uint64_t best = UINT64_MAX;
  const auto& msgs = pub.messages();
  for (std::size_t i = 1; i < msgs.size(); ++i) {
    best = std::min(best, evigrid::testing::stamp_of(msgs[i]->left) - evigrid::testing::stamp_of(msgs[i - 1]->left));
  }
  return best;
}


TEST(GigeSocketBuffer, ThreeFramesAtLeastFourMiBCappedByRmemMax) {
  constexpr std::size_t kMiB = std::size_t{1} << 20;
  const std::size_t xb3 = 1280 * 960;  // one Bayer frame
  // Small frames: the 4 MiB floor; a large rmem_max does not raise it.
  EXPECT_EQ(stream_socket_buffer_bytes(512 * 512, 64 * kMiB), 4 * kMiB);
  // Big frames with room: three of them.
  EXPECT_EQ(stream_socket_buffer_bytes(4 * xb3, 64 * kMiB), 12 * xb3);
  // This machine's 4 MiB cap: three 1280x960 frames (3.5 MiB) still fit, four times that does not
  // (less than three frames: the driver warns and counts it).
  EXPECT_EQ(stream_socket_buffer_bytes(xb3, 4 * kMiB), 4 * kMiB);
  EXPECT_EQ(stream_socket_buffer_bytes(4 * xb3, 4 * kMiB), 4 * kMiB);
  // rmem_max unknown (or 0): what is wanted.
  EXPECT_EQ(stream_socket_buffer_bytes(4 * xb3, std::nullopt), 12 * xb3);
  EXPECT_EQ(stream_socket_buffer_bytes(4 * xb3, 0), 12 * xb3);
  // On Linux the file is there and holds a positive number.
  const std::optional<std::size_t> rmem = read_rmem_max();
  ASSERT_TRUE(rmem.has_value());
  EXPECT_GT(*rmem, 0U);
}

TEST(StereoDriver, SocketBufferShortOfThreeFramesIsCountedPerStream) {
  // 1400 x 1200 Mono8: three frames are 4.8 MiB. Where net.core.rmem_max is below that (4 MiB on
  // this machine) each of the two streams opens short of three frames and is counted (and warned
  // about); where it is not, none is. Frames flow either way.
  EVIGRID_RUN_IN_NETNS();
  const cv::Mat texture = random_texture(1400, 1200, 9);
  FakeCamera cam_l("127.0.0.1", "GVL", texture);
  FakeCamera cam_r("127.0.0.2", "GVR", texture);
  RecordingPublisher<StereoPair> pub;
  CameraConfig cfg = two_camera_config();
  cfg.region = Region{0, 0, 1400, 1200};
  cfg.frame_rate_hz = 10.0;
  StereoDriver driver(cfg, pub);
  driver.start();
  ASSERT_TRUE(wait_for([&] { return driver.counters().frames_left >= 3; }, seconds(30)));
  driver.stop();
  const std::optional<std::size_t> rmem = read_rmem_max();
  const bool expect_short = rmem && *rmem > 0 && *rmem < 3U * 1400U * 1200U;
  EXPECT_EQ(driver.counters().socket_buffers_short, expect_short ? 2U : 0U) << "rmem_max " << rmem.value_or(0);
}

TEST(PairDecision, PairsWithinToleranceAndDropsTheOlderOtherwise) {
  EXPECT_EQ(decide_pair(1000, 1400, 500), PairDecision::kPair);
  EXPECT_EQ(decide_pair(1400, 1000, 500), PairDecision::kPair);
  EXPECT_EQ(decide_pair(1000, 1500, 500), PairDecision::kPair);  // tolerance inclusive
  EXPECT_EQ(decide_pair(1000, 1501, 500), PairDecision::kDropLeft);
  EXPECT_EQ(decide_pair(2000, 1000, 500), PairDecision::kDropRight);
  EXPECT_EQ(decide_pair(7, 7, 0), PairDecision::kPair);
}

TEST(PixelFormatName, MapsGenicamNamesAndRefusesOthers) {
  EXPECT_EQ(pixel_format_from_name("Mono8"), PixelFormat::kMono8);
  EXPECT_EQ(pixel_format_from_name("BayerGB8"), PixelFormat::kBayerGB8);
  EXPECT_EQ(pixel_format_from_name("BayerGR8"), PixelFormat::kBayerGR8);
  EXPECT_EQ(pixel_format_from_name("BayerRG8"), PixelFormat::kBayerRG8);
  EXPECT_EQ(pixel_format_from_name("BayerBG8"), PixelFormat::kBayerBG8);
  EXPECT_FALSE(pixel_format_from_name("Mono16"));
  EXPECT_FALSE(pixel_format_from_name("RGB8"));
}

TEST(StereoDriver, MissingDeviceNamesAreRefusedAtStart) {
  RecordingPublisher<StereoPair> pub;
  CameraConfig cfg;
  cfg.left = "127.0.0.1";
  StereoDriver driver(cfg, pub);
  try {
    driver.start();
    FAIL() << "started without a right camera";
  } catch (const CameraError& e) {
    EXPECT_NE(std::string(e.what()).find("camera.right"), std::string::npos) << e.what();
  }
}

/// Why `got` differs from what the fake camera served (empty when it does not): the differing
/// pixels and rows, and whether it is the other camera's texture (a stream fed by the wrong camera).
std::string mismatch(const cv::Mat& got, const cv::Mat& served, const cv::Mat& other) {
  if (got.size() != served.size() || got.type() != served.type()) {
    return "size " + std::to_string(got.cols) + "x" + std::to_string(got.rows) + " type " + std::to_string(got.type());
  }
  const cv::Mat diff = got.rowRange(1, got.rows) != served.rowRange(1, served.rows);
  const int n = cv::countNonZero(diff);
  if (n == 0) return "";
  int first_row = -1;
  int last_row = -1;
  for (int r = 0; r < diff.rows; ++r) {
    if (cv::countNonZero(diff.row(r)) == 0) continue;
    if (first_row < 0) first_row = r + 1;
    last_row = r + 1;
  }
  int rows_of_other = 0;  // rows holding the other camera's pixels instead (merged frames)
  for (int r = 1; r < got.rows; ++r) {
    if (cv::countNonZero(got.row(r) != other.row(r)) == 0) ++rows_of_other;
  }
  return std::to_string(n) + " pixels differ, rows " + std::to_string(first_row) + ".." + std::to_string(last_row) +
         ", " + std::to_string(rows_of_other) + " rows are the other camera's";
}

// Pixels that arrive are the pixels the fake served, in the pair they were served in. Only what
// the fake cameras guarantee is asserted: over loopback under load a frame can lose packets (then
// it is dropped and counted, LostPacketsAreCountedAndAcquisitionContinues checks that) or a
// camera can miss its heartbeat and be reopened; neither may ever corrupt a published image.
// This test once failed about one run in 20-50 here (one in four elsewhere): Aravis' packet-socket
// receiver took the left camera's GVSP packets while the right stream was being created, and as
// both fakes number their frames alike they were merged into the right stream's first frame
// (rows 1..447 or only the leader from the left camera). The driver now uses UDP sockets
// (stereo_driver.cpp, open_camera); the row-0 stamp checks below catch a stray leader.
TEST(StereoDriver, TwoCamerasDeliverIntactPairedImages) {
  EVIGRID_RUN_IN_NETNS();
  const cv::Mat left = random_texture(512, 512, 11);
  const cv::Mat right = shifted(left);
  FakeCamera cam_l("127.0.0.1", "GVL", left);
  FakeCamera cam_r("127.0.0.2", "GVR", right);
  ASSERT_TRUE(cam_l.running() && cam_r.running());

  RecordingPublisher<StereoPair> pub;
  CameraConfig cfg = two_camera_config();
  cfg.frame_rate_hz = 10.0;
  StereoDriver driver(cfg, pub);
  driver.start();
  ASSERT_TRUE(wait_for([&] { return pub.size() >= 15; }, seconds(30))) << pub.size() << " pairs";
  driver.stop();

  const StereoDriverCounters c = driver.counters();
  // stream_buffers per camera, pushed once per open (a reopened camera gets a fresh set).
  EXPECT_EQ(c.stream_buffers, 8U + 4U * c.reopens);
  EXPECT_EQ(c.pairs, pub.size());
  const auto served_stamps = [](const FakeCamera& cam) {
    std::vector<std::uint64_t> v;
    for (const auto& f : cam.fills()) v.push_back(f.timestamp_ns);
    return v;
  };
  const std::vector<std::uint64_t> stamps_l = served_stamps(cam_l);
  const std::vector<std::uint64_t> stamps_r = served_stamps(cam_r);
  std::uint64_t last_seq = 0;
  bool first = true;
  for (const auto& p : pub.messages()) {
    const auto tl = evigrid::testing::stamp_of(p->left);
    const auto tr = evigrid::testing::stamp_of(p->right);
    const std::string pair = "pair " + std::to_string(p->seq) + " (left stamp " + std::to_string(tl) +
                             ", right stamp " + std::to_string(tr) + ", " + std::to_string(c.dropped_incomplete) +
                             " incomplete, " + std::to_string(c.reopens) + " reopens)";
    ASSERT_EQ(mismatch(p->left, left, right), "") << "left pixels of " << pair;
    ASSERT_EQ(mismatch(p->right, right, left), "") << "right pixels of " << pair;
    // Each image is a frame its own camera filled (row 0 carries the fill's device timestamp).
    EXPECT_NE(std::find(stamps_l.begin(), stamps_l.end(), tl), stamps_l.end()) << pair;
    EXPECT_NE(std::find(stamps_r.begin(), stamps_r.end(), tr), stamps_r.end()) << pair;
    EXPECT_EQ(p->format, PixelFormat::kMono8);
    const auto skew_ns = static_cast<std::int64_t>(tr) - static_cast<std::int64_t>(tl);
    EXPECT_LE(std::llabs(skew_ns), cfg.pair_tolerance_us * 1000) << pair;
    EXPECT_EQ(p->pair_skew_us, skew_ns / 1000);
    EXPECT_GT(to_micros(p->stamp), 0);
    if (!first) {
      EXPECT_GT(p->seq, last_seq);
    }
    last_seq = p->seq;
    first = false;
  }
  // frame_rate_hz = 10 reached the cameras: frames 100 ms apart on average (the fake's default is
  // 25 Hz, 40 ms). The mean, not the minimum: a loaded machine delivers a late frame right before
  // the next one now and then.
  const auto& msgs = pub.messages();
  ASSERT_GE(msgs.size(), 2U);
  const auto t0 = evigrid::testing::stamp_of(msgs.front()->left);
  const auto t1 = evigrid::testing::stamp_of(msgs.back()->left);
  EXPECT_GE((t1 - t0) / (msgs.size() - 1), 70'000'000U);
}

TEST(StereoDriver, ZeroTolerancePairsOnlyIdenticalStampsAndCountsTheRest) {
  // Two fake cameras fill on their own threads: their device stamps sometimes agree to the
  // nanosecond (both wake on the same frame tick) and often do not. With zero tolerance every
  // published pair has skew 0, and every frame left without such a partner is dropped and counted.
  EVIGRID_RUN_IN_NETNS();
  FakeCamera cam_l("127.0.0.1", "GVL", random_texture(512, 512, 1));
  FakeCamera cam_r("127.0.0.2", "GVR", random_texture(512, 512, 2));
  RecordingPublisher<StereoPair> pub;
  CameraConfig cfg = two_camera_config();
  cfg.pair_tolerance_us = 0;
  StereoDriver driver(cfg, pub);
  driver.start();
  ASSERT_TRUE(wait_for([&] { return driver.counters().dropped_unpaired >= 20; }, seconds(60)));
  driver.stop();
  const StereoDriverCounters c = driver.counters();
  for (const auto& p : pub.messages()) EXPECT_EQ(p->pair_skew_us, 0);
  EXPECT_EQ(c.pairs, pub.size());
  // Each pair took one frame of each camera; each unpaired drop one frame of one camera.
  EXPECT_GE(c.frames_left + c.frames_right, 2 * c.pairs + c.dropped_unpaired);
}

TEST(StereoDriver, SideBySideFrameIsSplitIntoLeftAndRight) {
  EVIGRID_RUN_IN_NETNS();
  const cv::Mat left = random_texture(320, 240, 3);
  const cv::Mat right = shifted(left);
  cv::Mat both;
  cv::hconcat(left, right, both);
  FakeCamera cam("127.0.0.1", "GVS", both);
  RecordingPublisher<StereoPair> pub;
  CameraConfig cfg;
  cfg.layout = StereoLayout::kSideBySide;
  cfg.left = "127.0.0.1";
  cfg.region = Region{0, 0, 640, 240};
  cfg.frame_rate_hz = 25.0;
  StereoDriver driver(cfg, pub);
  driver.start();
  ASSERT_TRUE(wait_for([&] { return pub.size() >= 5; }, seconds(30)));
  driver.stop();
  for (const auto& p : pub.messages()) {
    ASSERT_EQ(p->left.cols, 320);
    ASSERT_EQ(p->left.rows, 240);
    EXPECT_TRUE(pixels_equal(p->left, left));
    // The right half's row 0 is the tail of the stamp row; compare rows 1.. only.
    EXPECT_TRUE(pixels_equal(p->right, right));
    EXPECT_EQ(p->pair_skew_us, 0);
  }
}

TEST(StereoDriver, SettingsReachTheCamera) {
  EVIGRID_RUN_IN_NETNS();
  FakeCamera cam_l("127.0.0.1", "GVL", random_texture(256, 128, 5));
  FakeCamera cam_r("127.0.0.2", "GVR", random_texture(256, 128, 6));
  RecordingPublisher<StereoPair> pub;
  CameraConfig cfg = two_camera_config();
  cfg.pixel_format = "BayerGB8";
  cfg.region = Region{8, 4, 256, 128};
  cfg.exposure_us = 20000.0;
  cfg.gain_db = 3.0;
  StereoDriver driver(cfg, pub);
  driver.start();
  ASSERT_TRUE(wait_for([&] { return pub.size() >= 3; }, seconds(30)));
  driver.stop();
  const auto& p = *pub.messages().back();
  EXPECT_EQ(p.format, PixelFormat::kBayerGB8);
  EXPECT_EQ(p.left.cols, 256);
  EXPECT_EQ(p.left.rows, 128);
  EXPECT_EQ(p.right.size(), p.left.size());
  EXPECT_EQ(evigrid::testing::exposure_of(p.left), 20000U);
  EXPECT_EQ(evigrid::testing::gain_of(p.right), 3U);
  EXPECT_EQ(p.exposure_us, 20000);
  EXPECT_EQ(cam_l.fills().back().pixel_format, static_cast<std::uint32_t>(ARV_PIXEL_FORMAT_BAYER_GB_8));
}

TEST(StereoDriver, RefusedSettingNamesTheFeature) {
  EVIGRID_RUN_IN_NETNS();
  FakeCamera cam_l("127.0.0.1", "GVL", random_texture(64, 64, 7));
  FakeCamera cam_r("127.0.0.2", "GVR", random_texture(64, 64, 8));
  RecordingPublisher<StereoPair> pub;
  CameraConfig cfg = two_camera_config();
  cfg.trigger = "NoSuchLine";
  StereoDriver driver(cfg, pub);
  try {
    driver.start();
    FAIL() << "a trigger source the camera does not have was accepted";
  } catch (const CameraError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("TriggerSource"), std::string::npos) << what;
    EXPECT_NE(what.find("127.0.0.1"), std::string::npos) << what;
  }
}

TEST(StereoDriver, SoftwareTriggerPacesBothCameras) {
  EVIGRID_RUN_IN_NETNS();
  FakeCamera cam_l("127.0.0.1", "GVL", random_texture(128, 128, 9));
  FakeCamera cam_r("127.0.0.2", "GVR", random_texture(128, 128, 10));
  RecordingPublisher<StereoPair> pub;
  CameraConfig cfg = two_camera_config();
  cfg.trigger = "software";
  cfg.frame_rate_hz = 4.0;
  // The driver triggers the cameras one GVCP write after the other, so their frames are a round
  // trip apart: about a millisecond, but beyond the default 5 ms on a loaded or sanitised (TSan)
  // run. 50 ms still lies far below the 250 ms trigger period, so no frame can pair wrongly.
  cfg.pair_tolerance_us = 50'000;
  StereoDriver driver(cfg, pub);
  driver.start();
  ASSERT_TRUE(wait_for([&] { return pub.size() >= 6; }, seconds(30)));
  driver.stop();
  // Free running the fake sends every 40 ms; triggered at 4 Hz, frames are 250 ms apart. The bound
  // sits between the two with room for scheduling jitter on a loaded machine.
  EXPECT_GE(min_step_ns(pub), 120'000'000U);
}

TEST(StereoDriver, LostPacketsAreCountedAndAcquisitionContinues) {
  EVIGRID_RUN_IN_NETNS();
  auto proc_l = evigrid::testing::start_fake_camera_process("127.0.0.1", 1);
  auto proc_r = evigrid::testing::start_fake_camera_process("127.0.0.2", 1);
  ASSERT_TRUE(proc_l && proc_r) << "arv-fake-gv-camera-0.8 did not start";
  for (const bool resend : {true, false}) {
    SCOPED_TRACE(resend ? "packet_resend on" : "packet_resend off");
    RecordingPublisher<StereoPair> pub;
    CameraConfig cfg = two_camera_config();
    cfg.packet_resend = resend;
    StereoDriver driver(cfg, pub);
    driver.start();
    ASSERT_TRUE(wait_for([&] { return driver.counters().dropped_incomplete >= 3; }, seconds(40)));
    const std::uint64_t pairs_at_loss = driver.counters().pairs;
    // Acquisition goes on after the losses.
    ASSERT_TRUE(wait_for([&] { return driver.counters().pairs >= pairs_at_loss + 10; }, seconds(40)));
    driver.stop();
    const StereoDriverCounters c = driver.counters();
    EXPECT_GT(c.missing_packets, 0U);
    EXPECT_EQ(c.reopens, 0U);
    if (resend) {
      EXPECT_GT(c.resend_requests, 0U);
    } else {
      EXPECT_EQ(c.resend_requests, 0U);
    }
    for (const auto& p : pub.messages()) {
      ASSERT_EQ(p->left.cols, 512);
      ASSERT_EQ(p->right.rows, 512);
    }
  }
}

TEST(StereoDriver, KilledCameraIsReopened) {
  EVIGRID_RUN_IN_NETNS();
  auto proc_l = evigrid::testing::start_fake_camera_process("127.0.0.1");
  auto proc_r = evigrid::testing::start_fake_camera_process("127.0.0.2");
  ASSERT_TRUE(proc_l && proc_r) << "arv-fake-gv-camera-0.8 did not start";
  RecordingPublisher<StereoPair> pub;
  CameraConfig cfg = two_camera_config();
  cfg.frame_timeout_ms = 800;
  cfg.reopen_initial_ms = 100;
  cfg.reopen_max_ms = 400;
  StereoDriver driver(cfg, pub);
  driver.start();
  ASSERT_TRUE(wait_for([&] { return pub.size() >= 5; }, seconds(30)));
  proc_r->kill();
  ASSERT_TRUE(wait_for([&] { return driver.counters().cameras_lost >= 1; }, seconds(30)));
  const std::uint64_t pairs_while_lost = driver.counters().pairs;
  proc_r = evigrid::testing::start_fake_camera_process("127.0.0.2");
  ASSERT_TRUE(proc_r);
  ASSERT_TRUE(wait_for([&] { return driver.counters().reopens >= 1; }, seconds(40)));
  ASSERT_TRUE(wait_for([&] { return driver.counters().pairs >= pairs_while_lost + 5; }, seconds(30)));
  driver.stop();
  const StereoDriverCounters c = driver.counters();
  EXPECT_TRUE(driver.counters().pairs >= pairs_while_lost + 5);
  EXPECT_GE(c.stream_buffers, 12U);  // 2 × 4 at start, 4 more for the reopened camera
}

}  // namespace
}  // namespace evigrid::drivers::gige
