// geometry.json writing and reading (a flat JSON object; no JSON library needed).
#include "tools/output/raster_geometry.hpp"

#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <fmt/format.h>

#include "tools/output/npy.hpp"

namespace evigrid::output {

std::optional<CellIndex> RasterGeometry::cell_of(double northing_m, double easting_m) const {
  GridGeometry g{resolution_m, origin_northing_m, origin_easting_m, width, height, Frame::kWorld};
  return g.cell_of(northing_m, easting_m);
}

RasterGeometry raster_geometry(const GridGeometry& world_grid, double origin_northing_m, double origin_easting_m) {
  return RasterGeometry{world_grid.resolution_m, origin_northing_m + world_grid.origin_x_m,
                        origin_easting_m + world_grid.origin_y_m, world_grid.width, world_grid.height};
}

void write_geometry_json(const std::filesystem::path& file, const RasterGeometry& g) {
  // %.17g keeps every bit of a double, so a map read back lies exactly where it was written.
  const std::string text = fmt::format(
      "{{\"frame\": \"utm_ned\", \"x_axis\": \"northing\", \"y_axis\": \"easting\", \"resolution_m\": {:.17g}, "
      "\"origin_northing_m\": {:.17g}, \"origin_easting_m\": {:.17g}, \"width\": {}, \"height\": {}}}\n",
      g.resolution_m, g.origin_northing_m, g.origin_easting_m, g.width, g.height);
  write_file_atomic(file, std::span<const char>(text.data(), text.size()));
}

namespace {
double number_field(const std::string& text, const std::string& key, const std::filesystem::path& file) {
  const std::string quoted = "\"" + key + "\"";
  const auto at = text.find(quoted);
  if (at == std::string::npos) throw std::runtime_error(file.string() + ": missing field '" + key + "'");
  auto colon = text.find(':', at + quoted.size());
  if (colon == std::string::npos) throw std::runtime_error(file.string() + ": malformed field '" + key + "'");
  ++colon;
  while (colon < text.size() && (text[colon] == ' ' || text[colon] == '\n' || text[colon] == '\t')) ++colon;
  double v = 0.0;
  const auto r = std::from_chars(text.data() + colon, text.data() + text.size(), v);
  if (r.ec != std::errc{} || !std::isfinite(v)) {
    throw std::runtime_error(file.string() + ": field '" + key + "' is not a number");
  }
  return v;
}
}  // namespace

RasterGeometry read_geometry_json(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error(file.string() + ": cannot open");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  RasterGeometry g;
  g.resolution_m = number_field(text, "resolution_m", file);
  g.origin_northing_m = number_field(text, "origin_northing_m", file);
  g.origin_easting_m = number_field(text, "origin_easting_m", file);
  const double w = number_field(text, "width", file);
  const double h = number_field(text, "height", file);
  if (!(g.resolution_m > 0.0)) throw std::runtime_error(file.string() + ": resolution_m must be positive");
  if (w < 0 || h < 0 || w != std::floor(w) || h != std::floor(h) || w > 1e6 || h > 1e6) {
    throw std::runtime_error(file.string() + ": width and height must be whole numbers of cells");
  }
  g.width = static_cast<int>(w);
  g.height = static_cast<int>(h);
  return g;
}

}  // namespace evigrid::output
