// Time association: which laser scan is fused with which stereo pair, and with which poses.
// Single-threaded (the pump), deterministic: its decisions depend only on the order and stamps of
// the messages it is given, never on timing.
//
// The rule (no hardware synchronisation between LD-MRS at 12.5 Hz and the stereo head at 16 Hz):
//  * every frame gets the vehicle pose at its OWN stamp (PoseSource::query); a frame waits in
//    here until the pose source can answer (the INS fix after it has arrived), and is skipped and
//    counted when it cannot (before the record, inside a gap);
//  * nothing waits for a future partner. Frames are decided oldest first (by stamp, then publish
//    ticket), each as soon as its OWN pose is known. At that moment the frame X is paired with the
//    oldest frame Y of the other stream that has ALREADY ARRIVED (is held here), when
//    |t_X − t_Y| ≤ pair_tolerance, no later held frame of X's stream is nearer to Y, and Y's pose
//    is known too; otherwise X goes alone (FG = LG or FG = SG') at once. A frame that arrives later
//    is never waited for: the only wait is for the pose fix at or after the frame's stamp (the INS
//    period, 20 ms at 50 Hz). Each frame is used at most once, so no evidence is counted twice in
//    the temporal merge. In replay the pump decides after every message, in the log's (strictly
//    time-ordered) publish order, so what is held at each decision — hence every pairing — depends
//    on the message order alone: deterministic, and the same for any thread count;
//  * a pair is fused in the vehicle frame at the STEREO time t_S: the laser grid is ray-cast with the
//    scanner pose expressed in that frame, T_S⁻¹·T_L·T_vehicle←scanner, so the laser evidence sits
//    where the vehicle saw it at t_L without resampling a grid; then FG = LG ⊕ SG' and FG is placed
//    in the world with the pose at t_S (the paper's LG ⊕ SG, both grids in one vehicle frame).
// Bounded: a stream may hold at most `limit` frames here. Beyond it the oldest is given back —
// counted as a drop in live mode (newest frames win), as a skip in replay (only when poses are
// missing for longer than the pool covers; deterministic because it depends on the order only).
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>

#include <boost/circular_buffer.hpp>

#include "evigrid/geometry.hpp"
#include "evigrid/time.hpp"
#include "pipeline/channel.hpp"
#include "pipeline/pose_source.hpp"

namespace evigrid::pipeline {

enum class Stream : std::uint8_t { kLaser = 0, kStereo = 1 };

struct PendingFrame {
  SlotIndex slot = 0;
  Timestamp stamp;
  std::uint64_t ticket = 0;  // global publish order, breaks stamp ties
};

/// What the pump turns into one frame unit of the graph.
struct Association {
  std::optional<PendingFrame> laser;
  std::optional<PendingFrame> stereo;
  Pose3 laser_pose = Pose3::Identity();   // vehicle -> world at t_L
  Pose3 stereo_pose = Pose3::Identity();  // vehicle -> world at t_S
  /// The frame the unit's local grids are in: t_S when there is a stereo pair, else t_L.
  [[nodiscard]] Timestamp reference_stamp() const { return stereo ? stereo->stamp : laser->stamp; }
  [[nodiscard]] const Pose3& reference_pose() const { return stereo ? stereo_pose : laser_pose; }
};

enum class GiveBack : std::uint8_t { kDropped, kSkipped };

struct AssociationParams {
  Micros pair_tolerance{25'000};
  std::size_t laser_limit = 4;   // frames a stream may hold here
  std::size_t stereo_limit = 4;
  Mode mode = Mode::kReplay;
};

class TimeAssociation {
 public:
  /// `give_back` is called for every frame not emitted (slot goes back to its channel).
  using GiveBackFn = std::function<void(Stream, SlotIndex, GiveBack)>;
  TimeAssociation(const AssociationParams& params, PoseSource& poses, GiveBackFn give_back);

  /// A frame in publish order. May give back the oldest frame of the stream (limit).
  void add(Stream s, const PendingFrame& f);
  /// The next decided association, if one is decided now. Call until it returns nullopt.
  [[nodiscard]] std::optional<Association> next();
  /// End of input: everything held becomes decidable (pending poses become None).
  void finish();
  [[nodiscard]] std::size_t held(Stream s) const { return buf(s).size(); }

 private:
  using Buffer = boost::circular_buffer<PendingFrame>;
  [[nodiscard]] Buffer& buf(Stream s) { return s == Stream::kLaser ? laser_ : stereo_; }
  [[nodiscard]] const Buffer& buf(Stream s) const { return s == Stream::kLaser ? laser_ : stereo_; }
  void give_back_front(Stream s, GiveBack why);

  AssociationParams params_;
  PoseSource& poses_;
  GiveBackFn give_back_;
  Buffer laser_;
  Buffer stereo_;
};

}  // namespace evigrid::pipeline
