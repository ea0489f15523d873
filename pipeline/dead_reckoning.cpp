// Dead reckoning from odometry (see dead_reckoning.hpp).
#include "pipeline/dead_reckoning.hpp"

#include <cmath>

namespace evigrid::pipeline {

namespace {
// Advances a state by dt with its own speed and yaw rate (midpoint heading).
void advance(double& x, double& y, double& yaw, double v, double w, double dt) {
  const double mid = yaw + 0.5 * w * dt;
  x += v * dt * std::cos(mid);
  y += v * dt * std::sin(mid);
  yaw += w * dt;
}
}  // namespace

DeadReckoningPoses::DeadReckoningPoses(bool stationary, std::size_t history)
    : stationary_(stationary), states_(history < 2 ? 2 : history) {}

void DeadReckoningPoses::add(const Odometry& odo) {
  if (states_.empty()) {
    states_.push_back(State{odo.stamp, 0.0, 0.0, 0.0, odo.speed_mps, odo.yaw_rate_radps});
    return;
  }
  const State& last = states_.back();
  if (odo.stamp <= last.t) return;  // not increasing: ignored
  State s = last;
  advance(s.x_m, s.y_m, s.yaw_rad, last.speed_mps, last.yaw_rate_radps, to_seconds(odo.stamp - last.t));
  s.t = odo.stamp;
  s.speed_mps = odo.speed_mps;
  s.yaw_rate_radps = odo.yaw_rate_radps;
  states_.push_back(s);
}

std::optional<double> DeadReckoningPoses::speed_mps(Timestamp t) const {
  if (stationary_ || states_.empty() || t < states_.front().t) return std::nullopt;
  std::size_t k = states_.size() - 1;
  while (states_[k].t > t) --k;
  return states_[k].speed_mps;
}

PoseSource::Result DeadReckoningPoses::query(Timestamp t) const {
  if (stationary_) return Result{Status::kReady, Pose3::Identity()};
  if (states_.empty() || t > states_.back().t) return Result{finished_ ? Status::kNone : Status::kPending, {}};
  if (t < states_.front().t) return Result{Status::kNone, {}};
  // The last state at or before t, then hold its speed and yaw rate up to t.
  std::size_t k = states_.size() - 1;
  while (states_[k].t > t) --k;
  State s = states_[k];
  advance(s.x_m, s.y_m, s.yaw_rad, s.speed_mps, s.yaw_rate_radps, to_seconds(t - s.t));
  return Result{Status::kReady, pose_from_xyzrpy(s.x_m, s.y_m, 0.0, 0.0, 0.0, s.yaw_rad)};
}

}  // namespace evigrid::pipeline
