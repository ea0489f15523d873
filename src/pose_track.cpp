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
    : params_(params), T_vehicle_ins_(T_vehicle_ins), T_ins_vehicle_(T_vehicle_ins.inverse()) {
  // Room for 512 live fixes (10 s at the INS's 50 Hz) before the FIFOs would grow: in a pipeline,
  // forget_before keeps a fraction of a second, so adding a fix never allocates after start-up.
  samples_.reserve(kReservedSamples);
  odometry_.reserve(kReservedSamples);
}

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

PoseTrack::AddResult PoseTrack::add(const Odometry& o) {
  const std::int64_t t = to_micros(o.stamp);
  if (!odometry_.empty() && t <= odometry_.back().t_us) return AddResult::kNotIncreasing;
  if (!std::isfinite(o.speed_mps) || !std::isfinite(o.yaw_rate_radps)) return AddResult::kNotFinite;
  const double ned_rate = params_.yaw_rate_left_positive ? -o.yaw_rate_radps : o.yaw_rate_radps;
  odometry_.push_back(OdoSample{t, o.speed_mps, ned_rate});
  return AddResult::kAdded;
}

std::optional<double> PoseTrack::odometry_speed(Timestamp stamp) const {
  const std::int64_t t = to_micros(stamp);
  auto it = std::upper_bound(odometry_.begin(), odometry_.end(), t,
                             [](std::int64_t v, const OdoSample& s) { return v < s.t_us; });
  if (it == odometry_.begin()) return std::nullopt;
  --it;  // latest sample at or before t
  if (t - it->t_us > params_.max_gap.count()) return std::nullopt;
  return it->speed_mps;
}

bool PoseTrack::dead_reckon(const Sample& from, std::int64_t t, PoseLookup& out) const {
  // Unicycle model in the ground plane, piecewise constant in the latest odometry sample, midpoint
  // heading per segment; roll and pitch kept from the fix. Every instant of [from, t] must have an
  // odometry sample at most max_gap old, and a sample at or after t must exist (no extrapolation
  // past the odometry's end).
  const std::int64_t max_gap = params_.max_gap.count();
  if (odometry_.empty() || odometry_.back().t_us < t) return false;
  auto it = std::upper_bound(odometry_.begin(), odometry_.end(), from.t_us,
                             [](std::int64_t v, const OdoSample& s) { return v < s.t_us; });
  if (it == odometry_.begin()) return false;
  --it;  // latest sample at or before the fix
  if (from.t_us - it->t_us > max_gap) return false;
  const Eigen::Vector3d fwd = from.rotation * Eigen::Vector3d::UnitX();
  const double yaw0 = std::atan2(fwd.y(), fwd.x());
  double yaw = yaw0;
  Eigen::Vector3d p = from.position;
  std::int64_t now = from.t_us;
  while (now < t) {
    const auto next = std::next(it);
    const std::int64_t seg_end = (next != odometry_.end() && next->t_us < t) ? next->t_us : t;
    if (seg_end - it->t_us > max_gap) return false;  // the sample would be too old by seg_end
    const double dt = 1e-6 * static_cast<double>(seg_end - now);
    const double dyaw = it->yaw_rate_radps * dt;
    const double mid = yaw + 0.5 * dyaw;
    p.x() += it->speed_mps * dt * std::cos(mid);
    p.y() += it->speed_mps * dt * std::sin(mid);
    yaw += dyaw;
    now = seg_end;
    if (next != odometry_.end() && next->t_us <= now) it = next;
  }
  out.status = PoseStatus::kOk;
  out.dead_reckoned = true;
  out.pose.linear() = (Eigen::AngleAxisd(yaw - yaw0, Eigen::Vector3d::UnitZ()) * from.rotation).toRotationMatrix();
  out.pose.translation() = p;
  return true;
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
    // An INS outage the odometry has outlived by more than max_gap: bridged (the rule in the header).
    if (params_.dead_reckoning && !odometry_.empty() &&
        Micros{odometry_.back().t_us - samples_.back().t_us} > params_.max_gap &&
        dead_reckon(samples_.back(), t, out)) {
      return out;
    }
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
    if (params_.dead_reckoning && dead_reckon(a, t, out)) return out;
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
  // Dead reckoning from the oldest kept fix needs the odometry sample at or before it.
  const std::int64_t keep_from = samples_.empty() ? t : std::min(t, samples_.front().t_us);
  while (odometry_.size() >= 2 && odometry_[1].t_us <= keep_from) odometry_.pop_front();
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
