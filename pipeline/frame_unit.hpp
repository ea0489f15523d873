// A frame unit: what travels through the flow graph (by pointer; units come from a pool allocated
// at start-up). It holds the slots of the laser scan and/or stereo pair the time association
// paired, their poses, the local grids LG, SG, FG in the unit's reference vehicle frame, and the
// stage stamps of the frame (monotonic clock, written in place: no allocation, no lock).
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string_view>

#include "evigrid/geometry.hpp"
#include "evigrid/grid.hpp"
#include "evigrid/messages.hpp"
#include "evigrid/pose_track.hpp"
#include "evigrid/time.hpp"
#include "pipeline/channel.hpp"

namespace evigrid::pipeline {

/// Stages stamped per frame, in flow order. kAssociate runs on the pump (pose lookup and pairing,
/// from the pop of the last member frame to the entry of the graph).
enum class Stage : std::uint8_t {
  kAssociate,
  kStereoPrep,   // demosaic, rectify, disparity
  kStereoModel,  // V/U-disparity, projection, SG
  kLaserGrid,    // polar ray casting, LG
  kFusion,       // discount SG -> SG', FG = LG ⊕ SG'
  kMerge,        // temporal merge into the global grids (serial, in sequence order)
  kLifelong,     // life-long layer update (serial)
  kSinks,        // per-frame sinks (serial)
  kCount,
};
inline constexpr std::size_t kStageCount = static_cast<std::size_t>(Stage::kCount);

constexpr std::string_view stage_name(Stage s) {
  constexpr std::array<std::string_view, kStageCount> names{
      "associate", "stereo_prep", "stereo_model", "laser_grid", "fusion", "merge", "lifelong", "sinks"};
  return names[static_cast<std::size_t>(s)];
}

struct StageInterval {
  MonoTime start{};
  MonoTime end{};
  [[nodiscard]] bool ran() const { return end != MonoTime{}; }
};

/// Per-frame latency record. Each stage writes only its own entry, from the one thread running it;
/// the graph's edges order the writes before the serial end reads them.
struct StageStamps {
  std::array<StageInterval, kStageCount> stage{};
  MonoTime laser_published{};   // when the laser driver published its scan (end-to-end start)
  MonoTime stereo_published{};  // when the stereo driver published its pair
  void reset() { *this = StageStamps{}; }
  void begin(Stage s) { stage[static_cast<std::size_t>(s)].start = mono_now(); }
  void end(Stage s) { stage[static_cast<std::size_t>(s)].end = mono_now(); }
  [[nodiscard]] const StageInterval& operator[](Stage s) const { return stage[static_cast<std::size_t>(s)]; }
  /// The first publish of the unit's frames (end-to-end latency runs from it).
  [[nodiscard]] MonoTime first_published() const {
    if (laser_published == MonoTime{}) return stereo_published;
    if (stereo_published == MonoTime{}) return laser_published;
    return std::min(laser_published, stereo_published);
  }
};

/// Opaque per-unit working memory of the stereo stage (disparity and histogram buffers),
/// made once per unit at start-up by StereoGridStage::make_scratch().
struct StereoScratch {
  virtual ~StereoScratch() = default;
};

struct FrameUnit {
  explicit FrameUnit(const GridGeometry& local)
      : laser_grid(local), stereo_grid(local), stereo_discounted(local), fused_grid(local) {
    conflict = make_aligned_floats(local.cells());
    stereo_hidden = make_aligned_floats(local.cells());
    fused_hidden = make_aligned_floats(local.cells());
  }

  std::uint64_t seq = 0;  // dense, global: the sequencer's key

  // Members (a pair or a single frame), as decided by the time association.
  bool has_laser = false;
  bool has_stereo = false;
  SlotIndex laser_slot = 0;
  SlotIndex stereo_slot = 0;
  const LaserScan* laser = nullptr;
  const StereoPair* stereo = nullptr;
  Timestamp laser_stamp{};
  Timestamp stereo_stamp{};
  Pose3 laser_pose = Pose3::Identity();   // vehicle -> world at laser_stamp
  Pose3 stereo_pose = Pose3::Identity();  // vehicle -> world at stereo_stamp
  /// The frame LG, SG and FG are in: the vehicle at reference_stamp (t_S for pairs, else t_L).
  Timestamp reference_stamp{};
  Pose3 reference_pose = Pose3::Identity();
  /// The scanner in the reference vehicle frame: T_ref⁻¹·T_L·T_vehicle←scanner.
  Pose3 scanner_in_reference = Pose3::Identity();
  /// The local world origin the poses are relative to (known once the first fix arrived).
  std::optional<LocalOrigin> origin;
  /// Vehicle speed at reference_stamp from odometry (PoseSource::speed_mps), none without odometry:
  /// the life-long layer's speed then comes from consecutive unit poses [m/s].
  std::optional<double> odometry_speed_mps;

  // Local grids in the reference vehicle frame (allocated once with the unit).
  EvidenceGrid laser_grid;   // LG (vacuous when !has_laser)
  EvidenceGrid stereo_grid;  // SG, undiscounted (vacuous when !has_stereo)
  EvidenceGrid stereo_discounted;  // SG' (by distance to the camera), written by the fusion stage
  EvidenceGrid fused_grid;   // FG = LG ⊕ SG'
  AlignedFloats conflict;    // per-cell conflict K of the fusion
  [[nodiscard]] std::span<float> conflict_plane() { return {conflict.get(), fused_grid.cells()}; }
  [[nodiscard]] std::span<const float> conflict_plane() const { return {conflict.get(), fused_grid.cells()}; }
  /// Per cell, the occupied mass of obstacles outside the laser band (sensor_fusion.hpp): of SG
  /// (written by the stereo model stage, 0 without stereo) and of SG' (α-discounted, written by
  /// the fusion stage), kOutOfStereoView where the camera did not look (everywhere without stereo);
  /// the temporal merge keeps it as the map's hidden belief.
  AlignedFloats stereo_hidden;
  AlignedFloats fused_hidden;
  [[nodiscard]] std::span<float> stereo_hidden_plane() { return {stereo_hidden.get(), stereo_grid.cells()}; }
  [[nodiscard]] std::span<const float> stereo_hidden_plane() const { return {stereo_hidden.get(), stereo_grid.cells()}; }
  [[nodiscard]] std::span<float> fused_hidden_plane() { return {fused_hidden.get(), fused_grid.cells()}; }
  [[nodiscard]] std::span<const float> fused_hidden_plane() const { return {fused_hidden.get(), fused_grid.cells()}; }

  std::unique_ptr<StereoScratch> stereo_scratch;
  StageStamps stamps;

  /// Branches (stereo, laser) still running for this unit; the last one forwards it to fusion.
  std::atomic<int> branches_left{0};

  /// Every stage calls hand_in() first and hand_out() last. The flow graph already orders the
  /// stages of a unit, but through oneTBB's compiled library, which ThreadSanitizer does not see;
  /// this counter states the same order in instrumented code (one uncontended atomic per stage).
  void hand_in() const { (void)handoff_.load(std::memory_order_acquire); }
  void hand_out() { handoff_.fetch_add(1, std::memory_order_acq_rel); }

 private:
  std::atomic<std::uint32_t> handoff_{0};
};

}  // namespace evigrid::pipeline
