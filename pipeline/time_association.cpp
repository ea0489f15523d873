// Time association: pose per frame at its own stamp; pairing with frames already held, never waiting
// for a partner still to come (rule in time_association.hpp).
#include "pipeline/time_association.hpp"

#include <algorithm>
#include <utility>

namespace evigrid::pipeline {

TimeAssociation::TimeAssociation(const AssociationParams& params, PoseSource& poses, GiveBackFn give_back)
    : params_(params),
      poses_(poses),
      give_back_(std::move(give_back)),
      laser_(std::max<std::size_t>(params.laser_limit, 1) + 1),
      stereo_(std::max<std::size_t>(params.stereo_limit, 1) + 1) {}

void TimeAssociation::give_back_front(Stream s, GiveBack why) {
  const PendingFrame f = buf(s).front();
  buf(s).pop_front();
  give_back_(s, f.slot, why);
}

void TimeAssociation::add(Stream s, const PendingFrame& f) {
  Buffer& b = buf(s);
  b.push_back(f);
  const std::size_t limit = std::max<std::size_t>(s == Stream::kLaser ? params_.laser_limit : params_.stereo_limit, 1);
  while (b.size() > limit) {
    give_back_front(s, params_.mode == Mode::kLive ? GiveBack::kDropped : GiveBack::kSkipped);
  }
}

void TimeAssociation::finish() {
  poses_.finish();
}

std::optional<Association> TimeAssociation::next() {
  const Micros tol = params_.pair_tolerance;
  for (;;) {
    if (laser_.empty() && stereo_.empty()) return std::nullopt;
    // X: the oldest frame held, by (stamp, publish ticket).
    Stream xs = Stream::kLaser;
    if (laser_.empty()) {
      xs = Stream::kStereo;
    } else if (!stereo_.empty()) {
      const PendingFrame& l = laser_.front();
      const PendingFrame& s = stereo_.front();
      if (std::pair(s.stamp, s.ticket) < std::pair(l.stamp, l.ticket)) xs = Stream::kStereo;
    }
    const Stream ys = xs == Stream::kLaser ? Stream::kStereo : Stream::kLaser;
    const PendingFrame x = buf(xs).front();
    const PoseSource::Result px = poses_.query(x.stamp);
    if (px.status == PoseSource::Status::kNone) {
      give_back_front(xs, GiveBack::kSkipped);
      continue;
    }
    if (px.status == PoseSource::Status::kPending) return std::nullopt;

    auto emit_alone = [&]() {
      buf(xs).pop_front();
      Association a;
      (xs == Stream::kLaser ? a.laser : a.stereo) = x;
      (xs == Stream::kLaser ? a.laser_pose : a.stereo_pose) = px.pose;
      return a;
    };

    // Every frame of the other stream held here is at or after x, so its front is x's nearest
    // partner among the frames that have arrived. Frames still to come are not waited for.
    if (!buf(ys).empty()) {
      const PendingFrame y = buf(ys).front();
      const Micros dt = y.stamp - x.stamp;
      const bool later_x_nearer = buf(xs).size() > 1 && std::chrono::abs(buf(xs)[1].stamp - y.stamp) < dt;
      if (dt <= tol && !later_x_nearer) {
        const PoseSource::Result py = poses_.query(y.stamp);
        if (py.status == PoseSource::Status::kNone) {
          give_back_front(ys, GiveBack::kSkipped);
          continue;
        }
        if (py.status == PoseSource::Status::kReady) {
          buf(xs).pop_front();
          buf(ys).pop_front();
          Association a;
          a.laser = xs == Stream::kLaser ? x : y;
          a.stereo = xs == Stream::kLaser ? y : x;
          a.laser_pose = xs == Stream::kLaser ? px.pose : py.pose;
          a.stereo_pose = xs == Stream::kLaser ? py.pose : px.pose;
          return a;
        }
        // y's pose is still pending (live only: in replay a frame held here is older than the fix
        // that made x's pose known): x does not wait for it.
      }
    }
    return emit_alone();
  }
}

}  // namespace evigrid::pipeline
