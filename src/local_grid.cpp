// The local grid geometry from its parameters.
#include "evigrid/local_grid.hpp"

#include <cmath>

namespace evigrid {

GridGeometry local_grid_geometry(const LocalGridParams& p) {
  GridGeometry g;
  g.resolution_m = p.resolution_m;
  g.origin_x_m = p.x_min_m;
  g.origin_y_m = p.y_min_m;
  g.width = static_cast<int>(std::lround((p.x_max_m - p.x_min_m) / p.resolution_m));
  g.height = static_cast<int>(std::lround((p.y_max_m - p.y_min_m) / p.resolution_m));
  g.frame = Frame::kVehicle;
  return g;
}

}  // namespace evigrid
