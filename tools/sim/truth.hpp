// Ground truth of a simulated drive, accumulated while the sensors are simulated and written under
// SIMDIR/ground_truth/ in the team's format (tools/sim/README.md, team notes):
//   truth_geometry.json, truth_labels.png (uint8 0 unobserved, 1 free, 2 static occupied, 3 moving
//   object at some time and never static), truth_obstacle_ids.png (uint16), truth_seen_frames.png
//   (uint16: sensor frames that observed the cell), truth_seen_moving_ms.png,
//   truth_seen_vacated_frames.png (uint16: frames that observed a moving-object cell after the
//   last moving object left it), obstacles.csv, objects.csv, vehicle.csv, README.txt.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <vector>

#include "evigrid/messages.hpp"
#include "tools/sim/render.hpp"
#include "tools/sim/scene.hpp"

namespace evigrid::sim {

/// Per-obstacle facts (obstacles.csv).
struct ObstacleTruth {
  int id = 0;
  ObjectClass cls = ObjectClass::kBuilding;
  bool dynamic = false;
  std::uint8_t height_band = 0;  // bit 1 below / 2 within / 4 above the laser planes, when in the fan
  std::uint64_t laser_hits = 0;  // simulated LD-MRS points on it over the drive
};

/// Height-band bits of obstacles.csv.
inline constexpr std::uint8_t kBandBelow = 1;
inline constexpr std::uint8_t kBandWithin = 2;
inline constexpr std::uint8_t kBandAbove = 4;

/// truth_seen_moving_ms.png counts the time a cell was in view as the life-long accumulator counts
/// it at its defaults (config lifelong: reference_speed_mps 3, max_cell_gap_s 0.25): each observing
/// frame adds the time since the cell's previous observing frame, at most kTruthMaxCellGapS, times
/// min(1, ego speed / kTruthReferenceSpeedMps). Standing still adds nothing, and a laser ray whose
/// 2-D path crosses a static obstacle's cell without hitting it (over or under it) adds nothing there.
inline constexpr double kTruthReferenceSpeedMps = 3.0;
inline constexpr double kTruthMaxCellGapS = 0.25;

class TruthAccumulator {
 public:
  explicit TruthAccumulator(const Scene& scene);

  /// A simulated scan at t (points in the scanner frame, truth from simulate_ldmrs).
  void add_scan(Timestamp t, const LaserScan& scan, const LaserTruth& truth);
  /// The left view's truth of a stereo frame at t; every `stride`-th pixel marks what it sees
  /// as observed when its depth lies within the scene's truth_ranges (stereo_near_m .. stereo_far_m)
  /// and its row within the stereo model's region of interest (stereo_roi_top/bottom_frac).
  void add_stereo(Timestamp t, const StereoTruth& truth, int stride = 4);

  [[nodiscard]] int width() const { return width_; }    // cells along x (northing)
  [[nodiscard]] int height() const { return height_; }  // cells along y (easting)
  /// Label per cell (row-major [iy][ix]) as it would be written now.
  [[nodiscard]] std::vector<std::uint8_t> labels() const;
  [[nodiscard]] const std::vector<std::uint16_t>& static_ids() const { return static_id_; }
  /// Per cell, as truth_seen_frames.png and truth_seen_moving_ms.png (in seconds) would hold them now.
  [[nodiscard]] const std::vector<std::uint16_t>& seen_frames() const { return seen_; }
  [[nodiscard]] const std::vector<float>& seen_moving_s() const { return seen_moving_s_; }
  /// Per cell, as truth_seen_vacated_frames.png would hold it now: sensor frames that observed a
  /// moving-object cell after the last moving object had left it (0 elsewhere).
  [[nodiscard]] const std::vector<std::uint16_t>& seen_vacated_frames() const { return seen_vacated_; }
  [[nodiscard]] std::vector<ObstacleTruth> obstacles() const { return obstacles_; }

  /// Writes every ground-truth file under `dir` (created). Throws std::runtime_error naming the file.
  void write(const std::filesystem::path& dir) const;

 private:
  [[nodiscard]] long cell_of(double x_m, double y_m) const;  // -1 outside
  /// `seen_id`: what the observation saw in the cell: kSeesAll (a camera pixel: whatever stands
  /// there), 0 (a laser ray's 2-D path crossing it: free space, not an obstacle it passed over or
  /// under) or the id of the object a laser point hit. Every observation counts in
  /// truth_seen_frames; in truth_seen_moving_ms a static obstacle's cell counts only the ones that
  /// saw that obstacle.
  static constexpr int kSeesAll = -1;
  void mark_seen(long cell, std::uint32_t frame, double t_s, double speed_factor, int seen_id = kSeesAll);
  /// min(1, ego speed / kTruthReferenceSpeedMps) at t.
  [[nodiscard]] double speed_factor_at(Timestamp t) const;
  void rasterise(const SceneObject& o, const Pose2& pose, const std::function<void(long)>& f) const;

  const Scene& scene_;
  int width_ = 0;
  int height_ = 0;
  std::vector<std::uint16_t> static_id_;
  std::vector<std::uint16_t> moving_id_;
  std::vector<std::uint16_t> seen_;
  std::vector<double> last_seen_s_;    // scene time of the cell's previous observing frame
  std::vector<float> seen_moving_s_;   // speed-scaled seconds in view (truth_seen_moving_ms.png)
  std::vector<double> vacated_s_;      // scene time from which no moving object covers the cell again
  std::vector<std::uint16_t> seen_vacated_;  // observing frames from then on (truth_seen_vacated_frames.png)
  std::vector<std::uint32_t> last_frame_;
  std::uint32_t frame_ = 0;
  std::vector<ObstacleTruth> obstacles_;  // index = object index in scene.objects
  std::vector<double> min_up_m_, max_up_m_;  // vertical extent of each object above the road
};

}  // namespace evigrid::sim
