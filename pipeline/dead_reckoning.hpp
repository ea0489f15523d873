// Pose source for live runs without an INS: dead reckoning from odometry (CAN speed and yaw rate),
// or, with no odometry at all, a vehicle standing at the origin (a fixed rig). The world is then
// the odometry frame: x forward and y right of the vehicle at the first message, origin (0, 0)
// (geometry.json says so: origin_northing_m = origin_easting_m = 0).
//
// Integration: between consecutive odometry messages the speed and yaw rate of the earlier one
// hold (zero-order hold), the heading integrated exactly and the position by the midpoint rule.
// A frame at t is Ready once a message at or after t arrived; before the first message it has no
// pose (None). With `stationary` (no odometry stream) every frame is Ready at the identity.
#pragma once

#include <boost/circular_buffer.hpp>

#include "pipeline/pose_source.hpp"

namespace evigrid::pipeline {

class DeadReckoningPoses final : public PoseSource {
 public:
  /// `history`: states kept for lookups behind the newest message (400 = 4 s at 100 Hz).
  explicit DeadReckoningPoses(bool stationary, std::size_t history = 400);
  void add(const InsPose& ins) override { (void)ins; }
  void add(const Odometry& odo) override;
  [[nodiscard]] Result query(Timestamp t) const override;
  /// The speed of the latest message at or before t (none before the first one, or stationary).
  [[nodiscard]] std::optional<double> speed_mps(Timestamp t) const override;
  void finish() override { finished_ = true; }
  [[nodiscard]] std::optional<LocalOrigin> origin() const override { return LocalOrigin{}; }

 private:
  struct State {
    Timestamp t;
    double x_m, y_m, yaw_rad;
    double speed_mps, yaw_rate_radps;
  };
  bool stationary_;
  bool finished_ = false;
  boost::circular_buffer<State> states_;
};

}  // namespace evigrid::pipeline
