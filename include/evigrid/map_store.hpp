// The persistent map: the global map (fused, laser-only and stereo-only layers with the conflict
// planes) and its life-long layer, saved so that the next drive over the same area continues it.
//
// File format (version 3, all little-endian), a sequence of checksummed chunks:
//   header  : "EVIGMAP1" (8 bytes), u32 version, f64 resolution_m, i32 tile_cells,
//             f64 origin_northing_m, f64 origin_easting_m, u8 clock.started, i64 clock.last_update_us,
//             i64 clock.timeout_clock_us, u64 map tiles, u64 life-long tiles, u32 CRC-32 of the above
//   map tile: i32 tx, i32 ty, then for fused, laser, stereo the planes m(∅) m(F) m(O) m(Ω)
//             (f32 × T² each), conflict_arrived, conflict_left, hidden, camera (f32 × T² each;
//             hidden is global_map.hpp's belief in structure outside the laser band, new in
//             version 2; camera the fused cell's camera weight, new in version 3: a version-2
//             file loads with every camera weight 1, and is saved as version 3),
//             u32 CRC-32 of the tile
//   ll tile : i32 tx, i32 ty, state (u8 × T²), accumulator_s (f32 × T²), last_update_us (i64 × T²),
//             last_clock_us (i64 × T²), u32 CRC-32 of the tile
//   trailer : "EVIGEND1", u64 total bytes before the trailer, u32 CRC-32 of the trailer fields
// Saving writes a temporary file in the same folder, fsyncs it and renames it over the target, so
// an interrupted save never damages the previous file. Both directions stream through a 1 MiB
// buffer (the save) or the file stream (the load), checksumming chunk by chunk: neither holds the
// whole file in memory, so a periodic save of a long drive's map costs no second copy of it. Loading refuses a file that is truncated,
// corrupt (a checksum), of a version it cannot read (before 2 or after 3), or whose tiling does not match what the caller expects,
// with a message naming the file and the byte offset; and, since a checksum only proves that the bytes
// are the ones written, a file holding a value no map can (a mass outside [0, 1] or NaN, masses not
// summing to 1 within 1e-3, a conflict or hidden belief outside [0, 1], a camera weight outside
// (0, 1], an accumulator that is negative or not finite, an unknown life-long state, a non-finite
// origin, a tile whose far corner is more than 4000 km from the origin, a clock.started other than
// 0 or 1, a negative clock or cell time, a cell's last_clock_us later than clock.timeout_clock_us),
// naming the tile, the layer and the cell as well. The header's checksum is checked before its
// version (all versions share the header), so a damaged version field reads as a corrupt file.
#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>

#include "evigrid/global_map.hpp"
#include "evigrid/lifelong.hpp"

namespace evigrid {

class MapFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Where the world frame's local origin lies on the UTM grid (team convention: a whole km).
struct MapOrigin {
  double northing_m = 0.0;
  double easting_m = 0.0;
  friend bool operator==(const MapOrigin&, const MapOrigin&) = default;
};

struct StoredMap {
  MapOrigin origin;
  GlobalMap map;
  LifelongLayer lifelong;
};

/// Saves atomically. Throws MapFileError naming the file on any failure (the old file is kept, the
/// temporary file removed). Returns what a save that succeeded could not make sure of, for the
/// caller's log: empty, or that the folder could not be fsynced after the rename.
std::string save_map(const std::filesystem::path& file, const GlobalMap& map, const LifelongLayer& lifelong,
                     const MapOrigin& origin);

/// Loads a saved map. `expected` is the tiling the caller is configured for: a file with another
/// resolution or tile size is refused (a mismatched map), as is any damaged file.
StoredMap load_map(const std::filesystem::path& file, const GlobalMapParams& expected);

/// CRC-32 (IEEE 802.3, as zlib) of a byte range, continuing from `crc`.
std::uint32_t crc32(const void* data, std::size_t size, std::uint32_t crc = 0);

}  // namespace evigrid
