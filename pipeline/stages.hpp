// The seams between the graph and the algorithms it runs. The graph (pipeline/graph.cpp) knows
// only these interfaces; tools/ hands it the implementations over the core models (laser model,
// stereo model, discount + Dempster kernel, global map + life-long layer), tests hand it their own.
//
// Thread rules: LaserGridStage, StereoGridStage and FusionStage are called concurrently for
// different units (const, no shared mutable state: per-unit memory lives in the unit).
// MapStage and FrameSink are called from the serial end only, in strict sequence order.
#pragma once

#include <memory>
#include <span>

#include "evigrid/geometry.hpp"
#include "evigrid/grid.hpp"
#include "evigrid/messages.hpp"
#include "pipeline/frame_unit.hpp"

namespace evigrid::pipeline {

class LaserGridStage {
 public:
  virtual ~LaserGridStage() = default;
  /// LG from one scan; `scanner_in_vehicle` places the scanner in the grid's vehicle frame.
  /// `lg` arrives vacuous with the local geometry.
  virtual void build(const LaserScan& scan, const Pose3& scanner_in_vehicle, EvidenceGrid& lg) const = 0;
};

class StereoGridStage {
 public:
  virtual ~StereoGridStage() = default;
  /// Working memory for one unit (called at start-up, once per unit).
  [[nodiscard]] virtual std::unique_ptr<StereoScratch> make_scratch() const = 0;
  /// Demosaic, rectify, disparity into the scratch.
  virtual void prepare(const StereoPair& pair, StereoScratch& scratch) const = 0;
  /// The stereo model from the scratch's disparity: SG in the vehicle frame (arrives vacuous) and
  /// its hidden plane (arrives 0): m(O) of the cells whose obstacle is outside the laser band.
  virtual void model(StereoScratch& scratch, EvidenceGrid& sg, std::span<float> hidden) const = 0;
};

class FusionStage {
 public:
  virtual ~FusionStage() = default;
  /// FG = LG ⊕ SG' with SG' the distance-discounted SG (written to `sg_discounted`); either input
  /// may be absent (nullptr): then FG is the other one (SG' for a stereo-only unit). Writes the
  /// per-cell conflict K (0 where there was nothing to combine). `sg_hidden` is SG's hidden plane
  /// (with sg); `fused_hidden` (arrives 0) receives it discounted like SG'.
  virtual void fuse(const EvidenceGrid* lg, const EvidenceGrid* sg, std::span<const float> sg_hidden,
                    EvidenceGrid& sg_discounted, EvidenceGrid& fg, std::span<float> conflict,
                    std::span<float> fused_hidden) const = 0;
};

class MapStage {
 public:
  virtual ~MapStage() = default;
  /// Temporal merge of the unit's grids into the global grids, with the unit's reference pose.
  virtual void merge(const FrameUnit& unit) = 0;
  /// Life-long layer update from what merge() just did.
  virtual void lifelong(const FrameUnit& unit) = 0;
};

}  // namespace evigrid::pipeline
