// Rendering grids and the life-long map to BGR images.
#include "tools/output/render.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

namespace evigrid::output {

namespace {
std::uint8_t to_byte(float v) { return static_cast<std::uint8_t>(std::clamp(v, 0.0F, 1.0F) * 255.0F + 0.5F); }

/// Visits the window's cells with the image pixel they land on: row = cells_x − 1 − (gx − min.gx).
template <class Tile, class FindTile, class F>
void for_each_window_cell(const GlobalMapParams& tiling, const WorldWindow& w, FindTile&& find, F&& f) {
  const Tile* cached = nullptr;
  TileCoord cached_coord{INT32_MIN, INT32_MIN};
  for (int r = 0; r < w.cells_x; ++r) {
    const std::int64_t gx = w.min_cell.gx + (w.cells_x - 1 - r);
    for (int c = 0; c < w.cells_y; ++c) {
      const WorldCell cell{gx, w.min_cell.gy + c};
      const TileCoord tc = tile_of(cell, tiling);
      if (!(tc == cached_coord)) {
        cached = find(tc);
        cached_coord = tc;
      }
      f(r, c, cached, cached ? index_in_tile(cell, tiling) : 0);
    }
  }
}
}  // namespace

cv::Vec3b mass_colour(const Bba& m) {
  const float grey = 0.5F * m.omega;
  return {to_byte(grey), to_byte(m.free + grey), to_byte(m.occ + grey)};
}

void render_local_grid(const EvidenceGrid& grid, cv::Mat& out) {
  const GridGeometry& g = grid.geometry();
  out.create(g.width, g.height, CV_8UC3);
  for (int ix = 0; ix < g.width; ++ix) {
    auto* row = out.ptr<cv::Vec3b>(g.width - 1 - ix);
    for (int iy = 0; iy < g.height; ++iy) row[iy] = mass_colour(grid.at(CellIndex{ix, iy}));
  }
}

WorldWindow window_around(const GlobalMapParams& tiling, double x_m, double y_m, double half_extent_m) {
  const int n = std::max(1, static_cast<int>(std::ceil(2.0 * half_extent_m / tiling.resolution_m)));
  const WorldCell centre = world_cell_of(x_m, y_m, tiling);
  return WorldWindow{WorldCell{centre.gx - n / 2, centre.gy - n / 2}, n, n};
}

WorldWindow window_of_map(const GlobalMap& map) {
  const auto coords = map.tile_coords();
  if (coords.empty()) return WorldWindow{WorldCell{0, 0}, 1, 1};
  std::int32_t tx0 = INT32_MAX, ty0 = INT32_MAX, tx1 = INT32_MIN, ty1 = INT32_MIN;
  for (const TileCoord c : coords) {
    tx0 = std::min(tx0, c.tx);
    ty0 = std::min(ty0, c.ty);
    tx1 = std::max(tx1, c.tx);
    ty1 = std::max(ty1, c.ty);
  }
  const int t = map.params().tile_cells;
  return WorldWindow{WorldCell{static_cast<std::int64_t>(tx0) * t, static_cast<std::int64_t>(ty0) * t},
                     (tx1 - tx0 + 1) * t, (ty1 - ty0 + 1) * t};
}

void render_lifelong(const LifelongLayer& layer, const LifelongParams& params, const WorldWindow& w, cv::Mat& out) {
  out.create(w.cells_x, w.cells_y, CV_8UC3);
  for_each_window_cell<LifelongTile>(
      layer.tiling(), w, [&](TileCoord c) { return layer.find_tile(c); },
      [&](int r, int c, const LifelongTile* tile, std::size_t index) {
        const auto s = tile ? static_cast<std::size_t>(layer.effective_state(*tile, index, params)) : 0U;
        out.at<cv::Vec3b>(r, c) = kStateColours[s];
      });
}

void render_global_masses(const GlobalMap& map, MapLayer layer, const WorldWindow& w, cv::Mat& out) {
  out.create(w.cells_x, w.cells_y, CV_8UC3);
  for_each_window_cell<MapTile>(
      map.params(), w, [&](TileCoord c) { return map.find_tile(c); },
      [&](int r, int c, const MapTile* tile, std::size_t index) {
        out.at<cv::Vec3b>(r, c) = mass_colour(tile ? tile->layer(layer).at(index) : kVacuous);
      });
}

void draw_trajectory(cv::Mat& image, const GlobalMapParams& tiling, const WorldWindow& w,
                     std::span<const Pose2> trajectory, int thickness) {
  if (image.empty() || w.cells_x == 0) return;
  const double sx = static_cast<double>(image.rows) / w.cells_x;  // pixels per cell (rows)
  const double sy = static_cast<double>(image.cols) / w.cells_y;
  auto pixel = [&](const Pose2& p) {
    const double fx = p.x_m / tiling.resolution_m - static_cast<double>(w.min_cell.gx);
    const double fy = p.y_m / tiling.resolution_m - static_cast<double>(w.min_cell.gy);
    return cv::Point(static_cast<int>(std::floor(fy * sy)), static_cast<int>(std::floor((w.cells_x - fx) * sx)));
  };
  for (std::size_t i = 1; i < trajectory.size(); ++i) {
    cv::line(image, pixel(trajectory[i - 1]), pixel(trajectory[i]), cv::Scalar(kTrajectoryColour), thickness);
  }
  if (trajectory.size() == 1) cv::circle(image, pixel(trajectory[0]), thickness, cv::Scalar(kTrajectoryColour), -1);
}

void camera_view(const cv::Mat& image_8u, int bayer_code, int height, cv::Mat& out) {
  cv::Mat bgr;
  if (image_8u.channels() == 3) bgr = image_8u;
  else if (bayer_code >= 0) cv::cvtColor(image_8u, bgr, bayer_code);
  else cv::cvtColor(image_8u, bgr, cv::COLOR_GRAY2BGR);
  const int width = std::max(1, bgr.cols * height / std::max(1, bgr.rows));
  cv::resize(bgr, out, cv::Size(width, height), 0, 0, cv::INTER_AREA);
}

}  // namespace evigrid::output
