// Stages over the core models (see core_stages.hpp).
#include "pipeline/core_stages.hpp"

#include <algorithm>
#include <cmath>

namespace evigrid::pipeline {

// --- poses -----------------------------------------------------------------------------------

void PoseTrackSource::add(const InsPose& ins) {
  if (track_.add(ins) != PoseTrack::AddResult::kAdded) {
    ++refused_;
    return;
  }
  // Keep the track short: frames wait here at most a few hundred ms behind the newest fix.
  if (++added_ % 256 == 0) track_.forget_before(ins.stamp - Micros{5'000'000});
}

void PoseTrackSource::add(const Odometry& odo) {
  if (track_.add(odo) != PoseTrack::AddResult::kAdded) ++odometry_refused_;
}

PoseSource::Result PoseTrackSource::query(Timestamp t) const {
  const PoseLookup p = track_.vehicle_pose(t);
  switch (p.status) {
    case PoseStatus::kOk:
      return Result{Status::kReady, p.pose};
    case PoseStatus::kNoData:
    case PoseStatus::kAfterRecord:
      return Result{finished_ ? Status::kNone : Status::kPending, {}};
    case PoseStatus::kBeforeRecord:
    case PoseStatus::kInGap:
      return Result{Status::kNone, {}};
  }
  return Result{Status::kNone, {}};
}

// --- laser -----------------------------------------------------------------------------------

void CoreLaserStage::build(const LaserScan& scan, const Pose3& scanner_in_vehicle, EvidenceGrid& lg) const {
  build_laser_grid(scan, scanner_in_vehicle, params_, lg, scratch_.local());
}

// --- stereo ----------------------------------------------------------------------------------

namespace {
struct ProcessorScratch final : StereoScratch {
  ProcessorScratch(const StereoParams& p, RemapTables m) : processor(p, std::move(m)) {}
  StereoProcessor processor;
  StereoStatus status = StereoStatus::kOk;
};
}  // namespace

std::unique_ptr<StereoScratch> CoreStereoStage::make_scratch() const {
  return std::make_unique<ProcessorScratch>(params_, maps_);
}

void CoreStereoStage::prepare(const StereoPair& pair, StereoScratch& scratch) const {
  auto& s = static_cast<ProcessorScratch&>(scratch);
  s.status = s.processor.prepare(pair.left, pair.right, pair.format);
  if (s.status == StereoStatus::kOk) s.status = s.processor.compute_disparity();
}

void CoreStereoStage::model(StereoScratch& scratch, EvidenceGrid& sg, std::span<float> hidden) const {
  auto& s = static_cast<ProcessorScratch&>(scratch);
  if (s.status == StereoStatus::kOk) {
    s.processor.estimate_ground();
    s.processor.detect_obstacles();
    s.processor.project(sg);
    const std::span<const float> h = s.processor.hidden();
    std::copy_n(h.begin(), std::min(h.size(), hidden.size()), hidden.begin());
  } else {
    std::fill(hidden.begin(), hidden.end(), kOutOfStereoView);  // the camera gave nothing to look with
  }  // else SG stays vacuous: a skipped frame adds no evidence (counted below)
  status_[static_cast<std::size_t>(s.status)].fetch_add(1, std::memory_order_relaxed);
}

const StereoProcessor* CoreStereoStage::processor_of(const StereoScratch* scratch) {
  const auto* s = dynamic_cast<const ProcessorScratch*>(scratch);
  return s != nullptr && s->status == StereoStatus::kOk ? &s->processor : nullptr;
}

std::array<std::uint64_t, kStereoStatusCount> CoreStereoStage::status_counts() const {
  std::array<std::uint64_t, kStereoStatusCount> out{};
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = status_[i].load(std::memory_order_relaxed);
  return out;
}

// --- fusion ----------------------------------------------------------------------------------

CoreFusionStage::CoreFusionStage(const FusionParams& params, const GridGeometry& local) : alpha_(local.cells()) {
  stereo_discount_table(local, 0.0, 0.0, params, alpha_);
}

void CoreFusionStage::fuse(const EvidenceGrid* lg, const EvidenceGrid* sg, std::span<const float> sg_hidden,
                           EvidenceGrid& sg_discounted, EvidenceGrid& fg, std::span<float> conflict,
                           std::span<float> fused_hidden) const {
  if (sg != nullptr) {
    sg_discounted = *sg;  // same geometry: copies the planes, no allocation
    discount_stereo_by_distance(sg_discounted, alpha_);
    // The hidden plane is a part of m(O): discounted by the same α_c.
    const std::size_t n = std::min({sg_hidden.size(), fused_hidden.size(), alpha_.size()});
    for (std::size_t i = 0; i < n; ++i) {
      fused_hidden[i] =
          sg_hidden[i] < 0.0F ? kOutOfStereoView : sg_hidden[i] * std::clamp(alpha_[i], 0.0F, 1.0F);
    }
  }
  if (lg != nullptr && sg != nullptr) {
    fuse_laser_stereo(*lg, sg_discounted, fused_hidden, fg, conflict);
    return;
  }
  fg = lg != nullptr ? *lg : sg_discounted;  // FG = LG or SG' (nothing to combine)
  std::fill(conflict.begin(), conflict.end(), 0.0F);
}

// --- map -------------------------------------------------------------------------------------

CoreMapStage::CoreMapStage(const MapStageParams& params)
    : params_(params), map_(params.global), lifelong_(params.global) {}

void CoreMapStage::merge(const FrameUnit& u) {
  const Pose2 pose = to_pose2(u.reference_pose);
  merge_into_global(map_, u.fused_grid, pose, params_.temporal, MapLayer::kFused, fused_report_,
                    u.has_stereo ? u.fused_hidden_plane() : std::span<const float>{},
                    u.has_stereo ? u.stereo_discounted.occ() : std::span<const float>{},
                    u.has_stereo ? u.stereo_discounted.free() : std::span<const float>{});
  if (u.has_laser) merge_into_global(map_, u.laser_grid, pose, params_.temporal, MapLayer::kLaser, side_report_);
  if (u.has_stereo) merge_into_global(map_, u.stereo_grid, pose, params_.temporal, MapLayer::kStereo, side_report_);
}

void CoreMapStage::lifelong(const FrameUnit& u) {
  // Speed: the odometry's at the unit's time when odometry is present (the pump put it in the unit),
  // else from consecutive unit poses (their stamps strictly ordered by the sequencer). Reversing
  // counts as moving: the life-long layer scales by |speed|.
  if (u.odometry_speed_mps) {
    speed_mps_ = std::abs(*u.odometry_speed_mps);
  } else if (previous_pose_ && u.reference_stamp > previous_stamp_) {
    const double dt = to_seconds(u.reference_stamp - previous_stamp_);
    speed_mps_ = (u.reference_pose.translation() - previous_pose_->translation()).head<2>().norm() / dt;
  }
  previous_pose_ = u.reference_pose;
  previous_stamp_ = u.reference_stamp;
  lifelong_.update(fused_report_, u.reference_stamp, speed_mps_, params_.lifelong);
}

}  // namespace evigrid::pipeline
