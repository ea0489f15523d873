// INS fixes to interpolated world poses (see include/evigrid/pose_track.hpp).
#include "evigrid/pose_track.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace evigrid {

LocalOrigin origin_from_first_fix(double northing_m, double easting_m) {
  return LocalOrigin{std::floor(northing_m / 1000.0) * 1000.0, std::floor(easting_m / 1000.0) * 1000.0};
}

Pose3 world_from_ins(const InsPose& f, const LocalOrigin& o) {
  return pose_from_xyzrpy(f.northing_m - o.northing_m, f.easting_m - o.easting_m, f.down_m, f.roll_rad,
                          f.pitch_rad, f.yaw_rad);
}

const char* to_string(PoseStatus s) {
  switch (s) {
    case PoseStatus::kOk: return "ok";
    case PoseStatus::kNoData: return "no INS fix yet";
    case PoseStatus::kBeforeRecord: return "before the first INS fix";
    case PoseStatus::kAfterRecord: return "after the last INS fix";
    case PoseStatus::kInGap: return "inside an INS gap longer than poses.max_gap";
  }
  return "?";
}

PoseTrack::PoseTrack(const PoseTrackParams& params, const Pose3& T_vehicle_ins)
    : params_(params), T_vehicle_ins_(T_vehicle_ins), T_ins_vehicle_(T_vehicle_ins.inverse()) {}

void PoseTrack::set_origin(const LocalOrigin& origin) {
  if (!samples_.empty() || origin_) {
    throw std::logic_error("PoseTrack::set_origin: the origin is already set (call it before the first fix)");
  }
  origin_ = origin;
}

PoseTrack::AddResult PoseTrack::add(const InsPose& f) {
  const std::int64_t t = to_micros(f.stamp);
  if (!samples_.empty() && t <= samples_.back().t_us) return AddResult::kNotIncreasing;
  for (const double v : {f.northing_m, f.easting_m, f.down_m, f.roll_rad, f.pitch_rad, f.yaw_rad}) {
    if (!std::isfinite(v)) return AddResult::kNotFinite;
  }
  if (params_.require_good_solution && !f.solution_good) return AddResult::kBadSolution;
  if (!origin_) origin_ = origin_from_first_fix(f.northing_m, f.easting_m);
  const Pose3 p = world_from_ins(f, *origin_);
  Eigen::Quaterniond q(p.linear());
  // Keep consecutive quaternions in one hemisphere so that interpolation never takes the long way
  // (slerp also checks, this keeps the stored sequence continuous across the ±π yaw wrap).
  if (!samples_.empty() && samples_.back().rotation.dot(q) < 0.0) q.coeffs() = -q.coeffs();
  samples_.push_back(Sample{t, p.translation(), q});
  return AddResult::kAdded;
}

PoseLookup PoseTrack::ins_pose(Timestamp stamp) const {
  PoseLookup out;
  if (samples_.empty()) return out;  // kNoData
  const std::int64_t t = to_micros(stamp);
  if (t < samples_.front().t_us) {
    out.status = PoseStatus::kBeforeRecord;
    return out;
  }
  if (t > samples_.back().t_us) {
    out.status = PoseStatus::kAfterRecord;
    return out;
  }
  // First sample strictly after t; t lies in [prev, next) or equals the last sample.
  const auto next = std::upper_bound(samples_.begin(), samples_.end(), t,
                                     [](std::int64_t v, const Sample& s) { return v < s.t_us; });
  const Sample& a = *std::prev(next);
  if (a.t_us == t || next == samples_.end()) {
    out.status = PoseStatus::kOk;
    out.pose.linear() = a.rotation.toRotationMatrix();
    out.pose.translation() = a.position;
    return out;
  }
  const Sample& b = *next;
  if (Micros{b.t_us - a.t_us} > params_.max_gap) {
    out.status = PoseStatus::kInGap;
    return out;
  }
  const double f = static_cast<double>(t - a.t_us) / static_cast<double>(b.t_us - a.t_us);
  out.status = PoseStatus::kOk;
  out.pose.linear() = a.rotation.slerp(f, b.rotation).toRotationMatrix();
  out.pose.translation() = a.position + f * (b.position - a.position);
  return out;
}

PoseLookup PoseTrack::vehicle_pose(Timestamp t) const {
  PoseLookup out = ins_pose(t);
  if (out.ok()) out.pose = out.pose * T_ins_vehicle_;
  return out;
}

void PoseTrack::forget_before(Timestamp stamp) {
  const std::int64_t t = to_micros(stamp);
  while (samples_.size() >= 2 && samples_[1].t_us <= t) samples_.pop_front();
}

std::optional<Timestamp> PoseTrack::first_stamp() const {
  if (samples_.empty()) return std::nullopt;
  return from_micros(samples_.front().t_us);
}

std::optional<Timestamp> PoseTrack::last_stamp() const {
  if (samples_.empty()) return std::nullopt;
  return from_micros(samples_.back().t_us);
}

}  // namespace evigrid
