// The pose lookup seam of the pipeline: where the vehicle was at a sensor time. The pump feeds it
// every INS fix and odometry message in publish order and asks it for the pose of each laser scan
// and stereo pair at that frame's own stamp. The implementation over helper B's PoseTrack
// (INS interpolation, gap limit, local origin) lives in pipeline/core_stages.hpp; tests use
// their own. Single-threaded: only the pump calls it.
#pragma once

#include <optional>

#include "evigrid/geometry.hpp"
#include "evigrid/messages.hpp"
#include "evigrid/pose_track.hpp"
#include "evigrid/time.hpp"

namespace evigrid::pipeline {

class PoseSource {
 public:
  enum class Status {
    kPending,  // nothing known at or after t yet: ask again when more has arrived
    kReady,    // `pose` holds the vehicle pose at t (vehicle -> local world)
    kNone,     // t will never have a pose (before the record, inside a long gap): skip the frame
  };
  struct Result {
    Status status = Status::kPending;
    Pose3 pose = Pose3::Identity();
  };

  virtual ~PoseSource() = default;
  virtual void add(const InsPose& ins) = 0;
  virtual void add(const Odometry& odo) { (void)odo; }
  [[nodiscard]] virtual Result query(Timestamp t) const = 0;
  /// The vehicle speed at t from odometry (CAN or vo.csv) when odometry covers t [m/s, forward
  /// positive]; none without odometry. Asked by the pump when a frame unit is made, so in replay
  /// the answer depends on the message order only (the life-long layer's speed, FrameUnit).
  [[nodiscard]] virtual std::optional<double> speed_mps(Timestamp t) const {
    (void)t;
    return std::nullopt;
  }
  /// No more input will come: a Pending answer becomes None from now on.
  virtual void finish() = 0;
  /// The local origin once known (from the first fix or a loaded map).
  [[nodiscard]] virtual std::optional<LocalOrigin> origin() const = 0;
};

}  // namespace evigrid::pipeline
