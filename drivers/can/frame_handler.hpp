// Turns CAN frames into evigrid messages, the same way for a live socket and a candump log:
// odometry from the configured signals, LD-MRS status frames counted and logged by name, and
// ego-motion frames for the scanner built when configured.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>

#include "drivers/can/can_config.hpp"
#include "drivers/can/can_frame.hpp"
#include "drivers/common/driver_log.hpp"
#include "evigrid/publisher.hpp"

namespace evigrid::drivers::can {

struct CanCounters {
  std::uint64_t frames = 0;
  std::uint64_t odometry_published = 0;
  std::uint64_t odometry_dropped = 0;  // no slot to publish into (shutdown)
  std::uint64_t error_frames = 0;      // CAN bus error frames
  std::uint64_t ldmrs_status_frames = 0;  // LD-MRS error/warning frames with a bit set
  std::uint64_t ego_motion_sent = 0;
  std::uint64_t short_frames = 0;      // a configured id (odometry signal, LD-MRS status) without its bytes
  std::uint64_t wrong_version_frames = 0;  // LD-MRS ego-motion frames (0x303–0x306 layout) whose byte 0 is not version 2
};

class CanFrameHandler {
 public:
  /// `odometry` may be null (no odometry wanted). `send`, when set, transmits a frame on the bus.
  CanFrameHandler(CanConfig config, Publisher<Odometry>* odometry, std::string source);

  void set_sender(std::function<bool(const CanFrame&)> send) { send_ = std::move(send); }
  void handle(const CanFrame& frame);
  [[nodiscard]] CanCounters counters() const;
  [[nodiscard]] const std::optional<LdmrsStatusRegisters>& last_ldmrs_status() const { return last_status_; }

 private:
  void publish_odometry(Timestamp stamp);
  void maybe_send_ego_motion(Timestamp stamp);

  CanConfig config_;
  Publisher<Odometry>* odometry_;
  std::string source_;
  std::function<bool(const CanFrame&)> send_;
  std::optional<double> speed_mps_;
  std::optional<double> yaw_rate_radps_;
  std::optional<Timestamp> last_sent_;
  std::optional<LdmrsStatusRegisters> last_status_;
  std::uint64_t seq_ = 0;
  std::atomic<std::uint64_t> frames_{0};
  std::atomic<std::uint64_t> odometry_published_{0};
  std::atomic<std::uint64_t> odometry_dropped_{0};
  std::atomic<std::uint64_t> ego_motion_sent_{0};
  RateLimitedCounter error_frames_;
  RateLimitedCounter ldmrs_status_;
  RateLimitedCounter short_frames_;
  RateLimitedCounter wrong_version_frames_;
};

}  // namespace evigrid::drivers::can
