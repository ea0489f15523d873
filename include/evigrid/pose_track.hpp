// Vehicle poses from INS fixes (RobotCar gps/ins.csv rows): world = north-east-down on the UTM grid,
// held relative to a local origin so that doubles keep millimetre precision; interpolated at any
// sensor time (linear in position, shortest-path slerp in rotation, as the RobotCar SDK's MATLAB
// code does — not the Python SDK's floor). A time outside the record, or inside a gap between fixes
// longer than PoseTrackParams::max_gap, has no pose: the caller skips the frame and counts the reason
// — unless odometry (speed, yaw rate, from CAN or vo.csv) covers the gap: then the pose is
// dead-reckoned from the fix before the gap (PoseLookup::dead_reckoned).
//
// The bridging rule (dead_reckoning on). An INS gap is a stretch longer than max_gap without a fix:
// between two fixes a < t < b with b − a > max_gap, or after the last fix a once odometry has
// arrived stamped more than max_gap after a (the INS is then known to be out: in time-ordered input
// no fix can still come within max_gap of a; this is what lets a frame in a gap get its pose before
// the INS comes back). A time t in a gap gets a pose when the odometry covers [a, t]: a sample at
// or before a no older than max_gap, a sample at or after t, and no two consecutive samples in
// between further apart than max_gap. The pose is then the fix a moved by the unicycle model (each
// sample's speed and yaw rate held until the next sample, midpoint heading; roll and pitch of a).
// Both cases give the same pose for the same t (only the fix a and the samples up to t enter it),
// so the answer does not depend on when it is asked. Never extrapolated: a time past the newest
// odometry sample has no dead-reckoned pose, and before the first fix there is none either.
// Odometry also gives the vehicle speed at t (odometry_speed()). No I/O, no threads.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include <Eigen/Geometry>

#include "evigrid/geometry.hpp"
#include "evigrid/messages.hpp"
#include "evigrid/time.hpp"

namespace evigrid {

/// The local world origin: world x = northing − northing_m, world y = easting − easting_m,
/// world z = down (not offset).
struct LocalOrigin {
  double northing_m = 0.0;
  double easting_m = 0.0;
  friend bool operator==(const LocalOrigin&, const LocalOrigin&) = default;
};

/// The team rule: the first INS fix of the log, each coordinate floored to a multiple of 1000 m.
LocalOrigin origin_from_first_fix(double northing_m, double easting_m);

/// T_world_ins of one fix relative to `origin`: T(n − n0, e − e0, down, roll, pitch, yaw) with
/// R = Rz(yaw)·Ry(pitch)·Rx(roll).
Pose3 world_from_ins(const InsPose& fix, const LocalOrigin& origin);

struct PoseTrackParams {
  /// Fixes further apart than this bound a gap: no pose strictly between them [us]. The INS runs at
  /// 50 Hz (20 ms), so the default tolerates a few lost rows.
  Micros max_gap{100'000};
  /// When true, rows whose ins_status is not INS_SOLUTION_GOOD are refused by add().
  bool require_good_solution = false;
  /// Inside an INS gap, dead-reckon from the fix before it with the odometry given to add(Odometry)
  /// when the odometry covers the time (the bridging rule above).
  bool dead_reckoning = true;
  /// Odometry yaw rate positive when turning left (vehicle convention, ISO 8855 / DIN 70000 as the
  /// LD-MRS ego-motion frames use); the NED yaw then decreases. False: positive turns right.
  bool yaw_rate_left_positive = true;
};

enum class PoseStatus : std::uint8_t {
  kOk,
  kNoData,        // no fix yet
  kBeforeRecord,  // earlier than the first fix
  kAfterRecord,   // later than the last fix (more fixes may still come)
  kInGap,         // between two fixes further apart than max_gap
};
const char* to_string(PoseStatus s);

struct PoseLookup {
  PoseStatus status = PoseStatus::kNoData;
  Pose3 pose = Pose3::Identity();
  bool dead_reckoned = false;  // from odometry across an INS gap, not interpolated
  [[nodiscard]] bool ok() const { return status == PoseStatus::kOk; }
};

namespace detail {

/// A FIFO over one std::vector: pop_front advances a head index, and the dead prefix is erased in
/// place (capacity kept) once it is at least half the storage and the vector is full. With a bounded
/// number of live elements (forget_before) the storage stops growing and push_back no longer
/// allocates, which std::deque (a block per 512 bytes crossed) does forever.
template <typename T>
class FifoVector {
 public:
  using const_iterator = typename std::vector<T>::const_iterator;
  void push_back(const T& v) {
    if (items_.size() == items_.capacity() && head_ > 0 && 2 * head_ >= items_.size()) {
      items_.erase(items_.begin(), items_.begin() + static_cast<std::ptrdiff_t>(head_));
      head_ = 0;
    }
    items_.push_back(v);
  }
  void pop_front() {
    if (++head_ == items_.size()) {
      items_.clear();
      head_ = 0;
    }
  }
  void reserve(std::size_t n) { items_.reserve(n); }
  [[nodiscard]] bool empty() const { return head_ == items_.size(); }
  [[nodiscard]] std::size_t size() const { return items_.size() - head_; }
  [[nodiscard]] const T& front() const { return items_[head_]; }
  [[nodiscard]] const T& back() const { return items_.back(); }
  [[nodiscard]] const T& operator[](std::size_t i) const { return items_[head_ + i]; }
  [[nodiscard]] const_iterator begin() const { return items_.begin() + static_cast<std::ptrdiff_t>(head_); }
  [[nodiscard]] const_iterator end() const { return items_.end(); }

 private:
  std::vector<T> items_;
  std::size_t head_ = 0;
};

}  // namespace detail

class PoseTrack {
 public:
  enum class AddResult : std::uint8_t { kAdded, kNotIncreasing, kNotFinite, kBadSolution };

  /// `T_vehicle_ins` is extrinsics/ins.txt (p_vehicle = T · p_ins).
  explicit PoseTrack(const PoseTrackParams& params = {}, const Pose3& T_vehicle_ins = Pose3::Identity());

  /// Fixes the local origin (a loaded map's). Must be called before the first add(); throws
  /// std::logic_error otherwise (start-up only).
  void set_origin(const LocalOrigin& origin);
  /// The origin: the fixed one, or the first fix's once a fix was added.
  [[nodiscard]] std::optional<LocalOrigin> origin() const { return origin_; }

  /// Appends a fix; stamps must increase strictly. Allocation-free in steady state when old fixes
  /// are dropped with forget_before().
  AddResult add(const InsPose& fix);
  /// Appends an odometry sample (stamps increasing; used inside INS gaps and for the speed).
  AddResult add(const Odometry& odo);
  /// The odometry speed at `t` [m/s, forward positive]: that of the latest sample at or before t
  /// (held as dead reckoning holds it) when it is at most max_gap old; none otherwise (no odometry,
  /// before the first sample, a stale stream).
  [[nodiscard]] std::optional<double> odometry_speed(Timestamp t) const;

  /// T_world_ins at `t` (the INS frame -> local world).
  [[nodiscard]] PoseLookup ins_pose(Timestamp t) const;
  /// T_world_vehicle at `t` = T_world_ins · T(ins.txt)⁻¹ (robotcar-format.md, Extrinsics).
  [[nodiscard]] PoseLookup vehicle_pose(Timestamp t) const;

  /// Drops fixes no query at or after `t` needs (keeps the last fix at or before `t`).
  void forget_before(Timestamp t);

  [[nodiscard]] std::size_t size() const { return samples_.size(); }
  [[nodiscard]] std::optional<Timestamp> first_stamp() const;
  [[nodiscard]] std::optional<Timestamp> last_stamp() const;
  [[nodiscard]] const PoseTrackParams& params() const { return params_; }
  [[nodiscard]] const Pose3& T_vehicle_ins() const { return T_vehicle_ins_; }

 private:
  struct Sample {
    std::int64_t t_us;
    Eigen::Vector3d position;  // local world [m]
    Eigen::Quaterniond rotation;
  };
  PoseTrackParams params_;
  Pose3 T_vehicle_ins_;
  Pose3 T_ins_vehicle_;
  std::optional<LocalOrigin> origin_;
  struct OdoSample {
    std::int64_t t_us;
    double speed_mps;
    double yaw_rate_radps;  // NED sign: positive increases yaw
  };
  static constexpr std::size_t kReservedSamples = 1024;  // per FIFO; it compacts at half dead
  [[nodiscard]] bool dead_reckon(const Sample& from, std::int64_t t_us, PoseLookup& out) const;
  detail::FifoVector<Sample> samples_;
  detail::FifoVector<OdoSample> odometry_;
};

}  // namespace evigrid
