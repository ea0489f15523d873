// The map a run writes under OUT/map/ (team convention, README "Outputs"):
//   geometry.json   where the rasters lie on the UTM grid (raster_geometry.hpp)
//   fused.npy       float32 (H, W, 4): [m(∅), m(F), m(O), m(Ω)] of the fused global grid
//   laser.npy       the same for the laser-only global grid
//   stereo.npy      the same for the stereo-only global grid
//   lifelong.png    uint8 (H, W): life-long state, 0 U, 1 CF, 2 CU, 3 CO, 4 FO (timeouts applied)
// The rasters cover the bounding box of the map's tiles; cells outside every tile are vacuous / U.
// And OUT/trajectory.csv, one row per frame that went into the map, with the pose used for it:
//   t_us,stream,northing,easting,down,roll,pitch,yaw   (stream: laser or stereo; [m], [rad])
#pragma once

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>

#include "evigrid/global_map.hpp"
#include "evigrid/lifelong.hpp"
#include "evigrid/pose_track.hpp"
#include "pipeline/sink.hpp"
#include "tools/output/write_failures.hpp"
#include "tools/output/raster_geometry.hpp"

namespace evigrid::output {

/// The raster covering every tile of `map` (and of `lifelong`), in UTM.
RasterGeometry map_raster_geometry(const GlobalMap& map, const LifelongLayer* lifelong, const LocalOrigin& origin);

/// The whole-map rasters (OUT/map/, OUT/map_lifelong.png, OUT/map_fused.png) are dense over the
/// tiles' bounding box: a map of two drives far apart would need more memory than the machine has.
/// Above this many cells (11585², 4.6 km square at 0.4 m; the .npy buffer is 16 bytes a cell) they
/// are refused with a message instead; the map itself is in OUT/map.evigmap either way.
inline constexpr std::int64_t kMaxRasterCells = std::int64_t{1} << 27;

/// Empty when the whole-map raster of `map` (and `lifelong`) holds at most kMaxRasterCells; else
/// why not (its size in cells and km), for the message.
std::string raster_too_large(const GlobalMap& map, const LifelongLayer* lifelong);

/// Writes OUT/map/ as above (each file atomically). Throws std::runtime_error naming the file
/// (or the folder, when the map is too large for a raster: raster_too_large()).
void write_map(const std::filesystem::path& map_dir, const GlobalMap& map, const LifelongLayer& lifelong,
               const LifelongParams& lifelong_params, const LocalOrigin& origin);

/// Appends a row per laser scan and stereo pair of each unit, with the pose it was placed with.
/// Buffered stdio: no allocation per frame.
class TrajectoryWriter final : public pipeline::FrameSink {
 public:
  explicit TrajectoryWriter(const std::filesystem::path& file);
  ~TrajectoryWriter() override;
  TrajectoryWriter(const TrajectoryWriter&) = delete;
  TrajectoryWriter& operator=(const TrajectoryWriter&) = delete;
  void on_frame(const pipeline::FrameUnit& unit) override;
  void on_finish() override;
  /// Rows that could not be written (the first failure logged; the file is incomplete from there).
  [[nodiscard]] const WriteFailures& failures() const { return failures_; }

 private:
  WriteFailures failures_;
  LineFile stream_;   // its rows
  std::string line_;  // the unit's rows being written (capacity kept: no allocation per frame)
};

}  // namespace evigrid::output
