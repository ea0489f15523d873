// metrics.csv and the metric plots (see metrics.hpp).
#include "tools/output/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>
#include <spdlog/spdlog.h>

#include "evigrid/alloc_tag.hpp"

#include "tools/output/plot.hpp"

namespace evigrid::output {

void QualitySums::add(const GridQuality& q) {
  cells += q.cells;
  observed += q.observed_cells;
  entropy += q.mean_entropy * static_cast<double>(q.cells);
  specificity += q.mean_specificity * static_cast<double>(q.cells);
  obs_entropy += q.observed_mean_entropy * static_cast<double>(q.observed_cells);
  obs_specificity += q.observed_mean_specificity * static_cast<double>(q.observed_cells);
}

GridQuality QualitySums::mean() const {
  GridQuality q;
  q.cells = cells;
  q.observed_cells = observed;
  if (cells > 0) {
    q.mean_entropy = entropy / static_cast<double>(cells);
    q.mean_specificity = specificity / static_cast<double>(cells);
  }
  if (observed > 0) {
    q.observed_mean_entropy = obs_entropy / static_cast<double>(observed);
    q.observed_mean_specificity = obs_specificity / static_cast<double>(observed);
  }
  return q;
}

namespace {
/// OUT/metrics.csv, its folder made.
std::string metrics_file(const std::filesystem::path& out_dir) {
  std::filesystem::create_directories(out_dir);
  return (out_dir / "metrics.csv").string();
}
}  // namespace

MetricsSink::MetricsSink(const pipeline::CoreMapStage& map, const std::filesystem::path& out_dir)
    : map_(map), out_dir_(out_dir), csv_(metrics_file(out_dir)) {
  line_.reserve(1024);  // a row is about 400 bytes: no allocation per frame
  line_ = "frame,seq,t_us";
  for (const char* g : {"laser", "stereo", "fused"}) {
    append_printf(line_, ",%s_entropy,%s_specificity,%s_obs_entropy,%s_obs_specificity,%s_observed_cells", g, g, g, g, g);
  }
  line_ += ",cells,fusion_conflict_mean,arrived_sum,left_sum,changed_cells,U,CF,CU,CO,FO\n";
  csv_.write(line_, failures_);
  rows_.reserve(kMaxPlotRows);
}

MetricsSink::~MetricsSink() = default;

void MetricsSink::on_frame(const pipeline::FrameUnit& unit) {
  const GlobalMap& map = map_.map();
  const GlobalMapParams& tiling = map.params();

  // Tiles under the local grid's footprint in the world (with one cell of margin).
  const Pose2 p = to_pose2(unit.reference_pose);
  const GridGeometry& g = unit.fused_grid.geometry();
  const double c = std::cos(p.yaw_rad), s = std::sin(p.yaw_rad);
  const double xs[2] = {g.origin_x_m, g.origin_x_m + g.width * g.resolution_m};
  const double ys[2] = {g.origin_y_m, g.origin_y_m + g.height * g.resolution_m};
  double wx0 = 1e300, wx1 = -1e300, wy0 = 1e300, wy1 = -1e300;
  for (const double x : xs) {
    for (const double y : ys) {
      const double wx = p.x_m + c * x - s * y, wy = p.y_m + s * x + c * y;
      wx0 = std::min(wx0, wx), wx1 = std::max(wx1, wx), wy0 = std::min(wy0, wy), wy1 = std::max(wy1, wy);
    }
  }
  const double m = tiling.resolution_m;
  const TileCoord t0 = tile_of(world_cell_of(wx0 - m, wy0 - m, tiling), tiling);
  const TileCoord t1 = tile_of(world_cell_of(wx1 + m, wy1 + m, tiling), tiling);
  for (std::int32_t tx = t0.tx; tx <= t1.tx; ++tx) {
    for (std::int32_t ty = t0.ty; ty <= t1.ty; ++ty) {
      const MapTile* tile = map.find_tile(TileCoord{tx, ty});
      if (tile == nullptr) continue;
      auto it = cache_.find(tile->coord);
      if (it == cache_.end()) {
        const MapGrowthScope growth;  // one entry per map tile: grows with the map, not per frame
        it = cache_.try_emplace(tile->coord).first;
      }
      auto& q = it->second;
      q[0] = grid_quality(tile->laser);
      q[1] = grid_quality(tile->stereo);
      q[2] = grid_quality(tile->fused);
    }
  }
  // Tiles no frame of this run has touched yet: those of a map continued with --map (the first
  // frame only; a run's own tiles are all made under a footprint). The totals cover the whole map.
  if (cache_.size() < map.tile_count()) {
    map.for_each_tile([&](const MapTile& tile) {
      if (cache_.count(tile.coord) != 0) return;
      const MapGrowthScope growth;
      cache_.try_emplace(tile.coord, std::array<GridQuality, 3>{grid_quality(tile.laser), grid_quality(tile.stereo),
                                                                 grid_quality(tile.fused)});
    });
  }
  std::array<QualitySums, 3> sums{};
  for (const auto& [coord, q] : cache_) {
    for (std::size_t l = 0; l < 3; ++l) sums[l].add(q[l]);
  }

  double conflict = 0.0;
  for (const float k : unit.conflict_plane()) conflict += k;
  const std::size_t local_cells = unit.conflict_plane().size();
  conflict = local_cells > 0 ? conflict / static_cast<double>(local_cells) : 0.0;
  const MergeReport& report = map_.last_fused_report();
  double arrived = 0.0, left = 0.0;
  for (const MergeReport::Cell& cell : report.cells) {
    arrived += cell.arrived;
    left += cell.left;
  }

  std::array<std::uint64_t, 5> states{};
  const LifelongLayer& ll = map_.lifelong_layer();
  const LifelongParams& lp = map_.params().lifelong;
  ll.for_each_tile([&](const LifelongTile& tile) {
    for (std::size_t i = 0; i < tile.state.size(); ++i) ++states[static_cast<std::size_t>(ll.effective_state(tile, i, lp))];
  });

  Row row;
  line_.clear();
  append_printf(line_, "%llu,%llu,%lld", static_cast<unsigned long long>(frames_), static_cast<unsigned long long>(unit.seq),
               static_cast<long long>(unit.reference_stamp.time_since_epoch().count()));
  for (std::size_t l = 0; l < 3; ++l) {
    const GridQuality q = sums[l].mean();
    // No observed cell: no observed mean (a gap in the plot rather than a misleading 0).
    const double nan = std::numeric_limits<double>::quiet_NaN();
    row.q[l] = {q.mean_entropy, q.mean_specificity, q.observed_cells > 0 ? q.observed_mean_entropy : nan,
                q.observed_cells > 0 ? q.observed_mean_specificity : nan};
    append_printf(line_, ",%.6f,%.6f,%.6f,%.6f,%zu", q.mean_entropy, q.mean_specificity, q.observed_mean_entropy,
                 q.observed_mean_specificity, q.observed_cells);
  }
  append_printf(line_, ",%zu,%.6f,%.4f,%.4f,%zu,%llu,%llu,%llu,%llu,%llu\n", sums[2].cells, conflict, arrived, left,
               report.changed_cells, static_cast<unsigned long long>(states[0]),
               static_cast<unsigned long long>(states[1]), static_cast<unsigned long long>(states[2]),
               static_cast<unsigned long long>(states[3]), static_cast<unsigned long long>(states[4]));
  csv_.write(line_, failures_);  // said when it happens (a live run goes on), reported at the end
  if (frames_ % rows_step_ == 0) {
    if (rows_.size() == kMaxPlotRows) {
      // Full at frame kMaxPlotRows·step: keep rows 0, 2, 4, … (frames 0, 2·step, …); this frame is
      // a multiple of the doubled step too.
      for (std::size_t i = 0; i < kMaxPlotRows / 2; ++i) rows_[i] = rows_[2 * i];
      rows_.resize(kMaxPlotRows / 2);
      rows_step_ *= 2;
    }
    rows_.push_back(row);
  }
  ++frames_;
}

void MetricsSink::on_finish() {
  csv_.close(failures_);
  try {
    write_metric_plots(out_dir_ / "plots", rows_, rows_step_, &failures_);
  } catch (const std::exception& e) {  // the plots folder cannot be made: said at the run's end
    failures_.add((out_dir_ / "plots").string() + ": " + e.what());
  }
}

void write_metric_plots(const std::filesystem::path& dir, const std::vector<MetricsSink::Row>& rows,
                        std::uint64_t rows_step, WriteFailures* failures) {
  std::filesystem::create_directories(dir);
  const std::array<const char*, 3> names{"laser", "stereo", "fused"};
  const std::array<cv::Scalar, 3> colours{cv::Scalar(200, 90, 0), cv::Scalar(0, 150, 0), cv::Scalar(0, 0, 220)};
  const std::array<const char*, 2> what{"entropy", "specificity"};
  for (std::size_t k = 0; k < 2; ++k) {
    cv::Mat image(2 * 300, 720, CV_8UC3, cv::Scalar(255, 255, 255));
    for (std::size_t panel = 0; panel < 2; ++panel) {
      std::vector<PlotSeries> series;
      for (std::size_t l = 0; l < 3; ++l) {
        PlotSeries s{names[l], colours[l], {}, static_cast<double>(rows_step)};
        s.y.reserve(rows.size());
        for (const MetricsSink::Row& r : rows) s.y.push_back(r.q[l][k + 2 * panel]);
        series.push_back(std::move(s));
      }
      const std::string title = std::string("mean ") + what[k] + (panel == 0 ? " (all cells)" : " (observed cells)");
      draw_line_plot(image, cv::Rect(0, static_cast<int>(panel) * 300, 720, 300), title, "frame", series);
    }
    const auto file = dir / (std::string(what[k]) + ".png");
    bool written = false;
    try {
      written = cv::imwrite(file.string(), image);
    } catch (const cv::Exception&) {
      written = false;  // OpenCV throws for some encoder failures, returns false for others
    }
    if (!written) {
      if (failures != nullptr) failures->add(file.string() + ": write failed");
      else spdlog::warn("could not write {}", file.string());
    }
  }
}

}  // namespace evigrid::output
