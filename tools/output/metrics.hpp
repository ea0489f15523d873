// OUT/metrics.csv and its plots (README "Outputs"), a per-frame sink at the serial end.
//
// One row per frame unit (after the unit is in the map), columns:
//   frame, seq, t_us,
//   for G in laser, stereo, fused (the GLOBAL grids, over every cell of the map's tiles):
//     G_entropy, G_specificity              mean over all cells (Yager, quality.hpp)
//     G_obs_entropy, G_obs_specificity      mean over observed cells (m(Ω) < 1 − 1e-6)
//     G_observed_cells
//   cells                                   cells of the map's tiles (the "all cells" count)
//   fusion_conflict_mean                    mean fusion conflict K of FG = LG ⊕ SG' over the local grid
//   arrived_sum, left_sum                   Σ over the cells the fused merge touched of P(F)·N(O), P(O)·N(F)
//   changed_cells                           cells re-initialised by that merge (conflict above threshold)
//   U, CF, CU, CO, FO                       life-long cells per state (timeouts applied), every tile
// At the end: OUT/plots/entropy.png and OUT/plots/specificity.png (the seed's Figures 7 and 8:
// laser, stereo, fused over frames; top panel all cells, bottom panel observed cells).
//
// Cost: grid_quality runs per tile and its sums are cached per tile; a frame recomputes only the
// tiles under the frame's local-grid footprint (placed with the reference pose, one cell of margin).
// Every merge of the frame — fused, laser-only and stereo-only — writes only cells inside that
// footprint, so it covers the tiles of the fused MergeReport and of the two side merges (whose
// reports the map stage does not keep). The totals are then summed over the cached tiles; the
// first frame also caches every tile no footprint covers (a map continued with --map).
#pragma once

#include <array>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <map>
#include <vector>

#include "evigrid/global_map.hpp"
#include "evigrid/quality.hpp"
#include "pipeline/core_stages.hpp"
#include "pipeline/sink.hpp"
#include "tools/output/write_failures.hpp"

namespace evigrid::output {

/// Mean quality over a set of grids, combined by cell counts.
struct QualitySums {
  std::size_t cells = 0;
  std::size_t observed = 0;
  double entropy = 0.0;  // Σ over cells
  double specificity = 0.0;
  double obs_entropy = 0.0;  // Σ over observed cells
  double obs_specificity = 0.0;
  void add(const GridQuality& q);
  [[nodiscard]] GridQuality mean() const;
};

class MetricsSink final : public pipeline::FrameSink {
 public:
  MetricsSink(const pipeline::CoreMapStage& map, const std::filesystem::path& out_dir);
  ~MetricsSink() override;
  MetricsSink(const MetricsSink&) = delete;
  MetricsSink& operator=(const MetricsSink&) = delete;
  void on_frame(const pipeline::FrameUnit& unit) override;
  void on_finish() override;

  /// Per-frame values kept for the plots: [layer][0 entropy, 1 specificity, 2 obs entropy, 3 obs spec]
  /// (the observed means NaN while nothing is observed).
  struct Row {
    std::array<std::array<double, 4>, 3> q{};
  };
  /// The rows kept for the plots: every rows_step()-th frame from frame 0. Bounded (a plot is 720 px
  /// wide; a drive of days must not grow the process): at kMaxPlotRows every other row is dropped
  /// and the step doubles. metrics.csv keeps every frame.
  [[nodiscard]] const std::vector<Row>& rows() const { return rows_; }
  [[nodiscard]] std::uint64_t rows_step() const { return rows_step_; }
  static constexpr std::size_t kMaxPlotRows = 4096;
  /// metrics.csv and the plots: what could not be written (counted, the first few logged).
  [[nodiscard]] const WriteFailures& failures() const { return failures_; }

 private:
  const pipeline::CoreMapStage& map_;
  std::filesystem::path out_dir_;
  std::map<TileCoord, std::array<GridQuality, 3>> cache_;
  std::vector<Row> rows_;
  std::uint64_t rows_step_ = 1;
  std::uint64_t frames_ = 0;
  WriteFailures failures_;
  LineFile csv_;      // OUT/metrics.csv
  std::string line_;  // the row being written (its capacity kept: no allocation per frame)
};

/// Writes the two plot images of `rows` (entropy.png, specificity.png) into `dir`.
/// rows[i] is frame i * rows_step. An image that cannot be written goes to `failures` (if given).
void write_metric_plots(const std::filesystem::path& dir, const std::vector<MetricsSink::Row>& rows,
                        std::uint64_t rows_step = 1, WriteFailures* failures = nullptr);

}  // namespace evigrid::output
