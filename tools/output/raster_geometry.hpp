// geometry.json: where a raster written by evigrid (a map, the simulator's ground truth) lies on
// the UTM grid. Schema (team convention, documented in the README):
//   {"frame":"utm_ned","x_axis":"northing","y_axis":"easting","resolution_m":R,
//    "origin_northing_m":N0,"origin_easting_m":E0,"width":W,"height":H}
// Arrays have shape (H, W) indexed [iy, ix]; cell (iy, ix) covers northing [N0+ix·R, N0+(ix+1)·R)
// and easting [E0+iy·R, E0+(iy+1)·R).
#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include "evigrid/grid.hpp"

namespace evigrid::output {

struct RasterGeometry {
  double resolution_m = 0.4;
  double origin_northing_m = 0.0;  // corner of cell (0, 0)
  double origin_easting_m = 0.0;
  int width = 0;   // cells along northing (x)
  int height = 0;  // cells along easting (y)

  /// The cell holding a UTM position, nullopt outside (exact at borders, as GridGeometry).
  [[nodiscard]] std::optional<CellIndex> cell_of(double northing_m, double easting_m) const;
  [[nodiscard]] double centre_northing(int ix) const { return origin_northing_m + (ix + 0.5) * resolution_m; }
  [[nodiscard]] double centre_easting(int iy) const { return origin_easting_m + (iy + 0.5) * resolution_m; }
};

/// From a world-frame grid and the local origin its coordinates are relative to.
RasterGeometry raster_geometry(const GridGeometry& world_grid, double origin_northing_m, double origin_easting_m);

/// Writes geometry.json atomically. Throws std::runtime_error naming the file.
void write_geometry_json(const std::filesystem::path& file, const RasterGeometry& g);
/// Reads it back; an error names the file and the missing or malformed field.
RasterGeometry read_geometry_json(const std::filesystem::path& file);

}  // namespace evigrid::output
