// Config section `grid`: the local grid in the vehicle frame and the global map tiling.
#include "tools/config/sections.hpp"

namespace evigrid::config {

void read_grid(ConfigNode node, GridParams& out) {
  LocalGridParams& l = out.local;
  node.get("resolution_m", l.resolution_m, 0.05, 2.0);
  node.get("x_min_m", l.x_min_m, -200.0, 200.0);
  node.get("x_max_m", l.x_max_m, -200.0, 200.0);
  node.get("y_min_m", l.y_min_m, -200.0, 200.0);
  node.get("y_max_m", l.y_max_m, -200.0, 200.0);
  if (!(l.x_max_m > l.x_min_m)) node.fail("x_max_m", "must be greater than x_min_m");
  if (!(l.y_max_m > l.y_min_m)) node.fail("y_max_m", "must be greater than y_min_m");
  const GridGeometry g = local_grid_geometry(l);
  if (static_cast<double>(g.width) * g.height > 4.0e6) {
    node.fail("resolution_m", "local grid of " + std::to_string(g.width) + " x " + std::to_string(g.height) +
                                  " cells is too large (at most 4 million cells)");
  }
  out.global.resolution_m = l.resolution_m;  // the map keeps the local resolution (no resampling loss)
  node.get("tile_cells", out.global.tile_cells, 8, 1024);
  node.finish();
}

}  // namespace evigrid::config
