// Recomputes the checksums of a map file's bytes in place (layout in include/evigrid/map_store.hpp):
// the header's, each whole map and life-long tile's, and the trailer's with its length field. Tests
// and the map fuzzer use it to make files whose checksums pass but whose values no map can hold (a
// writer's bug rather than a disk's), which load_map must still refuse.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>

#include "evigrid/map_store.hpp"

namespace evigrid::test {

/// Byte layout of a map file of `version` and `tile_cells` (format in map_store.hpp).
struct MapFileLayout {
  static constexpr std::size_t kHeader = 8 + 4 + 8 + 4 + 8 + 8 + 1 + 8 + 8 + 8 + 8;  // without its CRC
  static constexpr std::size_t kVersionAt = 8;
  static constexpr std::size_t kTileCellsAt = 20;
  static constexpr std::size_t kOriginAt = 24;
  static constexpr std::size_t kMapTilesAt = kHeader - 16;
  static constexpr std::size_t kLifelongTilesAt = kHeader - 8;
  std::size_t cells = 0;
  std::size_t map_tile = 0;       // bytes of one map tile without its CRC
  std::size_t lifelong_tile = 0;  // the same for a life-long tile
  MapFileLayout(std::uint32_t version, std::int64_t tile_cells)
      : cells(static_cast<std::size_t>(tile_cells * tile_cells)),
        map_tile(8 + cells * 4 * (version >= 3 ? 16 : 15)),
        lifelong_tile(8 + cells * (1 + 4 + 8 + 8)) {}
  /// Offset, inside a map tile, of plane `plane` (0–11: fused, laser, stereo × m(∅) m(F) m(O) m(Ω);
  /// 12 arrived, 13 left, 14 hidden, 15 camera) of cell `cell`.
  [[nodiscard]] std::size_t map_value(std::size_t plane, std::size_t cell) const { return 8 + (plane * cells + cell) * 4; }
  /// Offset, inside a life-long tile, of the accumulator of `cell`.
  [[nodiscard]] std::size_t accumulator(std::size_t cell) const { return 8 + cells + cell * 4; }
};

template <class T>
T read_at(const std::string& b, std::size_t at) {
  T v{};
  if (at + sizeof(T) <= b.size()) std::memcpy(&v, b.data() + at, sizeof(T));
  return v;
}

template <class T>
void write_at(std::string& b, std::size_t at, T v) {
  if (at + sizeof(T) <= b.size()) std::memcpy(b.data() + at, &v, sizeof(T));
}

/// Reseals as many whole chunks as `b` holds; false when the header is incomplete or its tile size
/// implausible (nothing past the header is touched then).
inline bool reseal_map_file(std::string& b) {
  constexpr std::size_t h = MapFileLayout::kHeader;
  if (b.size() < h + 4) return false;
  const auto seal = [&b](std::size_t at, std::size_t n) {
    if (at + n + 4 > b.size()) return false;
    write_at<std::uint32_t>(b, at + n, crc32(b.data() + at, n));
    return true;
  };
  seal(0, h);
  const auto tile_cells = read_at<std::int32_t>(b, MapFileLayout::kTileCellsAt);
  if (tile_cells <= 0 || tile_cells > 64) return false;  // the fuzzer's files are small
  const MapFileLayout layout(read_at<std::uint32_t>(b, MapFileLayout::kVersionAt), tile_cells);
  std::size_t at = h + 4;
  const auto map_tiles = read_at<std::uint64_t>(b, MapFileLayout::kMapTilesAt);
  const auto ll_tiles = read_at<std::uint64_t>(b, MapFileLayout::kLifelongTilesAt);
  for (std::uint64_t i = 0; i < map_tiles && seal(at, layout.map_tile); ++i) at += layout.map_tile + 4;
  for (std::uint64_t i = 0; i < ll_tiles && seal(at, layout.lifelong_tile); ++i) at += layout.lifelong_tile + 4;
  write_at<std::uint64_t>(b, at + 8, static_cast<std::uint64_t>(at));
  seal(at, 16);
  return true;
}

}  // namespace evigrid::test
