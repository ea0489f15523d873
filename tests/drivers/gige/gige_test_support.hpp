// Test support for the GigE Vision driver: a private network namespace per test (so that fake
// cameras can hold 127.0.0.1 and 127.0.0.2 without touching the machine's interfaces or racing
// other tests for the GVCP port), in-process Aravis fake cameras serving chosen images, and
// arv-fake-gv-camera-0.8 child processes.
//
// A test that needs cameras starts with EVIGRID_RUN_IN_NETNS(): outside a namespace it creates
// one (lo up, 127.0.0.2 added), re-runs just this test inside it under `ip netns exec`, reports
// the child's result and deletes the namespace (also on failure); inside, the body runs.
#pragma once

#include <sys/types.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <mutex>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core/mat.hpp>

namespace evigrid::testing {

/// Runs a shell command (stderr folded into stdout); its exit status, and its output appended to
/// `output` when given.
int run_command(const std::string& cmd, std::string* output = nullptr);

/// True in the re-executed child running inside the namespace.
bool in_netns_child();
/// Empty when namespaces can be used; otherwise why not (not root, no `ip netns`).
std::string netns_unavailable();
/// Runs the current test again inside a fresh namespace; records a failure if it fails there.
void rerun_current_test_in_netns();

#define EVIGRID_RUN_IN_NETNS()                                                       \
  do {                                                                               \
    if (!::evigrid::testing::in_netns_child()) {                                     \
      const std::string evigrid_why = ::evigrid::testing::netns_unavailable();       \
      if (!evigrid_why.empty()) GTEST_SKIP() << evigrid_why;                         \
      ::evigrid::testing::rerun_current_test_in_netns();                             \
      return;                                                                        \
    }                                                                                \
  } while (false)

/// What a fake camera's fill callback saw for one frame.
struct FillRecord {
  std::uint64_t timestamp_ns = 0;
  std::uint32_t exposure_us = 0;
  std::uint32_t gain = 0;
  std::uint32_t pixel_format = 0;
  int width = 0;
  int height = 0;
};

/// Row 0 of every served image carries the frame's device timestamp (bytes 0-7, little endian),
/// the exposure (8-11) and the gain (12-15) the camera was set to; the other rows come from
/// `image` (cropped or tiled to the frame size).
std::uint64_t stamp_of(const cv::Mat& served_image);
std::uint32_t exposure_of(const cv::Mat& served_image);
std::uint32_t gain_of(const cv::Mat& served_image);

/// An in-process Aravis GigE Vision fake camera on `address`, serving `image`.
class FakeCamera {
 public:
  FakeCamera(const std::string& address, const std::string& serial, cv::Mat image);
  ~FakeCamera();
  FakeCamera(const FakeCamera&) = delete;
  FakeCamera& operator=(const FakeCamera&) = delete;

  [[nodiscard]] bool running() const;
  /// Loses this fraction of the GVSP packets it sends.
  void set_packet_loss(double ratio);
  [[nodiscard]] std::vector<FillRecord> fills() const;
  /// Called by the camera's thread for each frame (through the fill-pattern callback).
  void on_fill(void* arv_buffer, std::uint32_t exposure_us, std::uint32_t gain, std::uint32_t pixel_format);

 private:
  void* gv_camera_ = nullptr;  // ArvGvFakeCamera*
  cv::Mat image_;
  mutable std::mutex mutex_;
  std::vector<FillRecord> fills_;
};

/// A child process (argv[0] looked up in PATH), killed (SIGKILL) and reaped on destruction.
/// With `log`, its stdout and stderr go to that file (created or truncated).
class ChildProcess {
 public:
  explicit ChildProcess(std::vector<std::string> argv, const std::string& log = "");
  ~ChildProcess();
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;
  void kill();
  /// Sends SIGINT (as Ctrl-C) and waits up to `limit` for the exit: its exit status, or -1 when
  /// it ended by a signal or did not end in time (then it is SIGKILLed).
  int interrupt_and_wait(std::chrono::seconds limit);
  [[nodiscard]] pid_t pid() const { return pid_; }

 private:
  pid_t pid_ = -1;
};

/// Starts arv-fake-gv-camera-0.8 on `address` (with `loss_per_thousand` GVSP packets lost) and
/// waits until it answers on GVCP.
std::unique_ptr<ChildProcess> start_fake_camera_process(const std::string& address, int loss_per_thousand = 0);

/// Polls `done` every 20 ms for at most `limit`; true when it became true.
bool wait_for(const std::function<bool()>& done, std::chrono::milliseconds limit);

/// A seeded random texture, CV_8UC1.
cv::Mat random_texture(int width, int height, std::uint64_t seed);

}  // namespace evigrid::testing
