// The pipeline's stages over the core models: PoseTrack (helper B), the laser model, the stereo
// discount + Dempster fusion, GlobalMap + LifelongLayer (helper E), the stereo processor (helper G).
// The composition root (tools/) builds these from the config and hands them to the Pipeline.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include <tbb/enumerable_thread_specific.h>

#include "evigrid/global_map.hpp"
#include "evigrid/laser_model.hpp"
#include "evigrid/lifelong.hpp"
#include "evigrid/pose_track.hpp"
#include "evigrid/sensor_fusion.hpp"
#include "evigrid/stereo_processor.hpp"
#include "pipeline/pose_source.hpp"
#include "pipeline/stages.hpp"

namespace evigrid::pipeline {

/// PoseSource over PoseTrack: the vehicle pose at t (T_world_vehicle). "After the record" is
/// pending until the input ends; before the record and inside a gap are final (skip).
class PoseTrackSource final : public PoseSource {
 public:
  explicit PoseTrackSource(PoseTrack& track) : track_(track) {}
  void add(const InsPose& ins) override;
  /// Odometry bridges INS gaps (PoseTrack's rule) and gives the speed.
  void add(const Odometry& odo) override;
  [[nodiscard]] Result query(Timestamp t) const override;
  [[nodiscard]] std::optional<double> speed_mps(Timestamp t) const override { return track_.odometry_speed(t); }
  void finish() override { finished_ = true; }
  [[nodiscard]] std::optional<LocalOrigin> origin() const override { return track_.origin(); }
  /// Fixes refused by the track (not increasing, not finite, bad solution).
  [[nodiscard]] std::uint64_t refused() const { return refused_; }
  /// Odometry samples refused by the track (not increasing, not finite).
  [[nodiscard]] std::uint64_t odometry_refused() const { return odometry_refused_; }

 private:
  PoseTrack& track_;
  bool finished_ = false;
  std::uint64_t refused_ = 0;
  std::uint64_t odometry_refused_ = 0;
  std::int64_t added_ = 0;
};

/// LG by build_laser_grid; one scratch per worker thread (the result does not depend on it).
class CoreLaserStage final : public LaserGridStage {
 public:
  explicit CoreLaserStage(const LaserModelParams& params) : params_(params) {}
  void build(const LaserScan& scan, const Pose3& scanner_in_vehicle, EvidenceGrid& lg) const override;

 private:
  LaserModelParams params_;
  mutable tbb::enumerable_thread_specific<LaserGridScratch> scratch_;
};

/// SG by StereoProcessor; one processor per frame unit (it holds the frame's buffers).
class CoreStereoStage final : public StereoGridStage {
 public:
  CoreStereoStage(const StereoParams& params, RemapTables maps) : params_(params), maps_(std::move(maps)) {}
  [[nodiscard]] std::unique_ptr<StereoScratch> make_scratch() const override;
  void prepare(const StereoPair& pair, StereoScratch& scratch) const override;
  void model(StereoScratch& scratch, EvidenceGrid& sg, std::span<float> hidden) const override;
  /// Frames per StereoStatus (kOk included).
  [[nodiscard]] std::array<std::uint64_t, kStereoStatusCount> status_counts() const;
  /// The processor that made a unit's SG, for its intermediate images (the Fig. 3 debug output);
  /// nullptr when the scratch is not this stage's or the frame was skipped.
  [[nodiscard]] static const StereoProcessor* processor_of(const StereoScratch* scratch);

 private:
  StereoParams params_;
  RemapTables maps_;
  mutable std::array<std::atomic<std::uint64_t>, kStereoStatusCount> status_{};
};

/// SG' = discount(SG) by distance to the camera (the vehicle-frame origin: vehicle = stereo frame,
/// and a unit's grids are in the stereo frame of its time), FG = LG ⊕ SG' by the SIMD kernel.
class CoreFusionStage final : public FusionStage {
 public:
  CoreFusionStage(const FusionParams& params, const GridGeometry& local);
  void fuse(const EvidenceGrid* lg, const EvidenceGrid* sg, std::span<const float> sg_hidden,
            EvidenceGrid& sg_discounted, EvidenceGrid& fg, std::span<float> conflict,
            std::span<float> fused_hidden) const override;

 private:
  std::vector<float> alpha_;  // α_c per local cell, computed once
};

struct MapStageParams {
  GlobalMapParams global;
  TemporalParams temporal;
  LifelongParams lifelong;
};

/// The serial end: the fused, laser-only and stereo-only global grids and the life-long layer.
/// Each unit is placed with its reference pose (LG was ray-cast into that frame, see
/// time_association.hpp); the laser-only and stereo-only layers take LG and SG undiscounted.
class CoreMapStage final : public MapStage {
 public:
  explicit CoreMapStage(const MapStageParams& params);
  void merge(const FrameUnit& unit) override;
  void lifelong(const FrameUnit& unit) override;

  [[nodiscard]] const GlobalMap& map() const { return map_; }
  [[nodiscard]] GlobalMap& map() { return map_; }
  [[nodiscard]] const LifelongLayer& lifelong_layer() const { return lifelong_; }
  [[nodiscard]] LifelongLayer& lifelong_layer() { return lifelong_; }
  [[nodiscard]] const MapStageParams& params() const { return params_; }
  /// The fused merge of the last unit (the life-long layer's input; metrics read it too).
  [[nodiscard]] const MergeReport& last_fused_report() const { return fused_report_; }
  /// Vehicle speed used for the last life-long update [m/s] (odometry's when the unit has it).
  [[nodiscard]] double last_speed_mps() const { return speed_mps_; }

 private:
  MapStageParams params_;
  GlobalMap map_;
  LifelongLayer lifelong_;
  MergeReport fused_report_;
  MergeReport side_report_;
  std::optional<Pose3> previous_pose_;
  Timestamp previous_stamp_{};
  double speed_mps_ = 0.0;
};

}  // namespace evigrid::pipeline
