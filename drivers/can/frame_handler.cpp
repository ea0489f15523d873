// CanFrameHandler: odometry and LD-MRS status from CAN frames.
#include "drivers/can/frame_handler.hpp"

#include <spdlog/spdlog.h>


namespace evigrid::drivers::can {

CanFrameHandler::CanFrameHandler(CanConfig config, Publisher<Odometry>* odometry, std::string source)
    : config_(std::move(config)), odometry_(odometry), source_(std::move(source)) {}

void CanFrameHandler::handle(const CanFrame& frame) {
  frames_.fetch_add(1, std::memory_order_relaxed);
  if (frame.error) {
    count_fault(error_frames_, source_, "CAN error frame id 0x" + fmt::format("{:08X}", frame.id));
    return;
  }
  if (config_.decode_ldmrs) {
    if (auto status = decode_ldmrs_status(frame, config_.ldmrs_base_id)) {
      last_status_ = status;
      if (any_bit(*status)) {
        count_fault(ldmrs_status_, source_, "LD-MRS reports " + describe_ldmrs_status(*status));
      }
      return;
    }
    if (!frame.extended && frame.id == config_.ldmrs_base_id + kLdmrsErrorOffset) {
      count_fault(short_frames_, source_,
                  fmt::format("LD-MRS status frame 0x{:03X} with {} data bytes{} (8 expected): skipped", frame.id,
                              frame.len, frame.remote ? " (remote request)" : ""));
      return;
    }
  }
  if (!config_.odometry.enabled) return;
  bool updated = false;
  // A frame with a configured id that does not hold the signal's bytes is counted, not ignored:
  // a DLC change on the vehicle bus must not silently stop the odometry.
  const auto on_signal_id = [&](const SignalSpec& spec) {
    return !frame.remote && frame.id == spec.id && frame.extended == spec.extended;
  };
  const auto wanted = [&](const SignalSpec& spec, const char* what) {
    if (!on_signal_id(spec)) return;
    count_fault(short_frames_, source_,
                fmt::format("{} frame 0x{:X} with {} data bytes: the signal needs bytes {}..{}; skipped", what,
                            frame.id, frame.len, spec.start_byte, spec.start_byte + spec.length_bytes - 1));
  };
  // A signal laid out as the LD-MRS ego-motion input (standard id 0x303–0x306, the value in bytes
  // 1..2) is that frame: byte 0 is its version, and a frame of another version is not decoded.
  const auto wrong_version = [&](const SignalSpec& spec, const char* what) {
    if (!is_ego_motion_layout(spec) || !on_signal_id(spec) || frame.len < 1 || frame.data[0] == kEgoMotionVersion) {
      return false;
    }
    count_fault(wrong_version_frames_, source_,
                fmt::format("{} frame 0x{:03X}: ego-motion version {} in byte 0 ({} expected); skipped", what, frame.id,
                            frame.data[0], kEgoMotionVersion));
    return true;
  };
  if (wrong_version(config_.odometry.speed, "speed") ||
      (config_.odometry.use_yaw_rate && wrong_version(config_.odometry.yaw_rate, "yaw-rate"))) {
    return;
  }
  if (auto v = decode_signal(frame, config_.odometry.speed)) {
    speed_mps_ = *v;
    updated = true;
  } else {
    wanted(config_.odometry.speed, "speed");
  }
  if (config_.odometry.use_yaw_rate) {
    if (auto w = decode_signal(frame, config_.odometry.yaw_rate)) {
      yaw_rate_radps_ = *w;
      updated = true;
    } else {
      wanted(config_.odometry.yaw_rate, "yaw-rate");
    }
  }
  // Publish on every update once each wanted signal has been seen: the latest of both.
  if (updated && speed_mps_ && (!config_.odometry.use_yaw_rate || yaw_rate_radps_)) {
    publish_odometry(frame.stamp);
    maybe_send_ego_motion(frame.stamp);
  }
}

void CanFrameHandler::publish_odometry(Timestamp stamp) {
  if (odometry_ == nullptr) return;
  Odometry* msg = odometry_->acquire();
  if (msg == nullptr) {
    odometry_dropped_.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  msg->stamp = stamp;
  msg->seq = seq_++;
  msg->speed_mps = *speed_mps_;
  msg->yaw_rate_radps = yaw_rate_radps_.value_or(0.0);
  odometry_->publish(msg);
  odometry_published_.fetch_add(1, std::memory_order_relaxed);
}

void CanFrameHandler::maybe_send_ego_motion(Timestamp stamp) {
  if (!config_.send_ego_motion || !send_) return;
  if (last_sent_ && to_seconds(stamp - *last_sent_) < config_.ego_motion_min_interval_s) return;
  last_sent_ = stamp;
  if (send_(encode_ego_velocity(*speed_mps_))) ego_motion_sent_.fetch_add(1, std::memory_order_relaxed);
  if (config_.odometry.use_yaw_rate && send_(encode_ego_yaw_rate(yaw_rate_radps_.value_or(0.0)))) {
    ego_motion_sent_.fetch_add(1, std::memory_order_relaxed);
  }
}

CanCounters CanFrameHandler::counters() const {
  CanCounters c;
  c.frames = frames_.load(std::memory_order_relaxed);
  c.odometry_published = odometry_published_.load(std::memory_order_relaxed);
  c.odometry_dropped = odometry_dropped_.load(std::memory_order_relaxed);
  c.error_frames = error_frames_.count();
  c.ldmrs_status_frames = ldmrs_status_.count();
  c.ego_motion_sent = ego_motion_sent_.load(std::memory_order_relaxed);
  c.short_frames = short_frames_.count();
  c.wrong_version_frames = wrong_version_frames_.count();
  return c;
}

}  // namespace evigrid::drivers::can
