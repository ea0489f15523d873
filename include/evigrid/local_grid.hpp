// Geometry of the local grids (laser LG, stereo SG, fused FG): one rectangle in the vehicle frame
// (x forward, y right), shared by every sensor model so that the grids align cell for cell.
#pragma once

#include "evigrid/grid.hpp"

namespace evigrid {

/// The local grid around the vehicle. Defaults: 0.4 m cells (the seed implementation's size),
/// x from −10 m (a little behind, for the laser's side rays and the vehicle's own length) to
/// +50 m (the LD-MRS is trusted to 50 m, the stereo model is useless beyond), y ±25 m (an 85°
/// laser fan reaches the sides at ~27 m ahead, a 66° camera at ~38 m; a street is narrower).
/// That is 150 × 125 cells. Extents are rounded to whole cells: width = round((x_max − x_min)/res).
struct LocalGridParams {
  double resolution_m = 0.4;  // [m] cell side
  double x_min_m = -10.0;     // [m] rear edge (vehicle frame)
  double x_max_m = 50.0;      // [m] front edge
  double y_min_m = -25.0;     // [m] left edge (y right, so negative is left)
  double y_max_m = 25.0;      // [m] right edge
  friend bool operator==(const LocalGridParams&, const LocalGridParams&) = default;
};

/// The GridGeometry (frame kVehicle) described by the params: origin (x_min, y_min).
[[nodiscard]] GridGeometry local_grid_geometry(const LocalGridParams& p);

}  // namespace evigrid
