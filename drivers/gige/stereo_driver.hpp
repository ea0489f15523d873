// The GigE Vision stereo driver: one thread that reads a stereo head through Aravis (two cameras
// paired by device timestamp, or one camera with both images side by side) and publishes
// StereoPair slots, pixels copied straight from the stream buffers into the slot's images.
//
// Faults on the hot path are counted, logged rate limited, and never stop acquisition: a buffer
// whose status is not SUCCESS (lost GVSP packets, frame timeout) is dropped; a frame with no
// partner within the tolerance is dropped; a camera that stops delivering (no buffer for
// frame_timeout_ms, or Aravis reports control lost) is closed and reopened with exponential
// backoff. Start-up errors (no such camera, a setting the camera refuses) throw CameraError naming
// the camera and the GenICam feature.
//
// Time: StereoPair::stamp is the host time (Unix µs) at which the left image's first packet
// arrived (Aravis' system timestamp). Pairing uses the cameras' device timestamps, so the two
// device clocks must be synchronised (a stereo head, PTP, or a shared trigger).
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string_view>

#include "drivers/gige/camera_config.hpp"
#include "evigrid/messages.hpp"
#include "evigrid/publisher.hpp"

namespace evigrid::drivers::gige {

/// A camera that cannot be opened or refuses a setting; the message names the camera and feature.
class CameraError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// GenICam PixelFormat name -> evigrid::PixelFormat (8-bit single-channel formats only).
std::optional<PixelFormat> pixel_format_from_name(std::string_view genicam_name);

/// Receive buffer for one GigE Vision stream's UDP socket [bytes]: three frames of `payload_bytes`,
/// at least 4 MiB, at most `rmem_max_bytes` (the kernel's net.core.rmem_max, when known: it caps the
/// socket buffer anyway, and asking Aravis for more lost every packet of a camera in another process
/// here). Below 3 · payload_bytes when the cap leaves less than three frames.
std::size_t stream_socket_buffer_bytes(std::size_t payload_bytes, std::optional<std::size_t> rmem_max_bytes);

/// net.core.rmem_max from /proc/sys/net/core/rmem_max; nullopt when it cannot be read.
std::optional<std::size_t> read_rmem_max();

/// What the driver counted since start(). A snapshot; safe to read while the driver runs.
struct StereoDriverCounters {
  std::uint64_t frames_left = 0;         // complete buffers from the left (or only) camera
  std::uint64_t frames_right = 0;        // complete buffers from the right camera
  std::uint64_t pairs = 0;               // StereoPairs published
  std::uint64_t dropped_incomplete = 0;  // buffers whose status was not SUCCESS
  std::uint64_t dropped_unpaired = 0;    // frames with no partner within the tolerance
  std::uint64_t dropped_bad_frame = 0;   // wrong pixel format or size, or no slot to fill
  std::uint64_t missing_packets = 0;     // GVSP packets the streams reported missing
  std::uint64_t resend_requests = 0;     // packet resend requests the streams sent
  std::uint64_t cameras_lost = 0;        // frame timeouts and control losses
  std::uint64_t reopens = 0;             // successful reopens after a loss
  std::uint64_t reopen_failures = 0;     // failed reopen attempts
  std::uint64_t stream_buffers = 0;      // buffers allocated for the streams (all opens)
  std::uint64_t socket_buffers_short = 0;  // stream opens whose UDP buffer holds < 3 frames (rmem_max)
};

class StereoDriver {
 public:
  /// `out` must outlive the driver.
  StereoDriver(CameraConfig config, Publisher<StereoPair>& out);
  ~StereoDriver();  // stops
  StereoDriver(const StereoDriver&) = delete;
  StereoDriver& operator=(const StereoDriver&) = delete;

  /// Opens and configures the camera(s), allocates and pushes the stream buffers, starts
  /// acquisition and the driver thread. Throws CameraError (nothing left running) on failure.
  void start();
  /// Stops the thread and acquisition, closes the cameras. Idempotent.
  void stop();
  /// False once the thread has ended by itself (the publisher returned no slot: shutdown).
  [[nodiscard]] bool running() const;

  [[nodiscard]] StereoDriverCounters counters() const;
  [[nodiscard]] const CameraConfig& config() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace evigrid::drivers::gige
