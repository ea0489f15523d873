// The global map of the whole drive (the seed's §II-D, Eq. 12): world-frame tiles of fixed size,
// created on first touch, holding the fused, laser-only and stereo-only layers; and the temporal
// merge GG_t = GG_{t−1} ⊕ FG with saturation bounds and conflict-driven change detection.
//
// World cells: cell (gx, gy) covers x ∈ [gx·res, (gx+1)·res), y ∈ [gy·res, (gy+1)·res) of the
// world frame (x = northing − origin_northing, y = easting − origin_easting). Tile (tx, ty) holds
// the cells gx ∈ [tx·T, (tx+1)·T), gy ∈ [ty·T, (ty+1)·T), T = tile_cells, stored row-major like a
// GridGeometry (index = (gy − ty·T)·T + (gx − tx·T)), so a tile is an EvidenceGrid of frame kWorld
// with origin (tx·T·res, ty·T·res). Tiles iterate in TileCoord order (tx, then ty): deterministic.
//
// Merge rules (decided here, pinned by tests/core/test_global_map.cpp):
// - Resampling: every world cell whose centre, taken into the vehicle frame with the inverse of
//   world_T_vehicle, falls in a local cell takes that local cell's BBA (nearest, no interpolation;
//   a centre on a local border belongs to the upper cell as GridGeometry::cell_of says). Local
//   cells that are (nearly) vacuous, m(Ω) ≥ 1 − min_evidence, leave the world cell untouched.
// - Combination: the prior P and the new evidence N are combined conjunctively; the conflict K is
//   split into arrived = P(F)·N(O) (free before, occupied now) and left = P(O)·N(F) (occupied
//   before, free now). If K > conflict_threshold (or K = 1), the cell is re-initialised to N and
//   reported as changed; otherwise it becomes P ⊕ N (Dempster, normalised by 1 − K).
// - Saturation: afterwards m(F) and m(O) are each capped at mass_cap, the excess moved to m(Ω),
//   so that no cell becomes certain and a later contrary observation can still register as
//   conflict.
// - Hidden structure (fused layer only, sensor_fusion.hpp: laser free evidence vouches only for
//   the scan planes): each tile keeps per cell a belief h ∈ [0, 1] that the cell holds an obstacle
//   outside the laser band. A merge given a hidden plane (the α-discounted stereo occupied mass of
//   such obstacles; kOutOfStereoView where the camera did not look) first updates h: with
//   h_new > 0, h ← 1 − (1 − h)·(1 − h_new) (the evidence of independent frames accumulates); with
//   h_new = 0 (the camera looked at the cell and saw no obstacle there) h ← (1 − hidden_decay)·h;
//   out of view, h is kept. Then the new free mass is discounted by h (discount_free_by_hidden)
//   before the combination. So a laser ray passing under an open door does not clear the door the
//   stereo saw, in this frame or a later one while the camera no longer sees it; and an obstacle
//   that moves away is released once the camera sees its cell empty. A cell re-initialised to
//   evidence without occupied mass (the obstacle left) sets h to 0.
//   With hidden_retracts_free (default), a frame with h_new > 0 first discounts the free mass the
//   cell already holds by h_new as well, so that the cell's free mass is discounted by the belief
//   it has now, not only by the belief it had when that free evidence came (exact for a cell
//   holding one free evidence while h has not decayed; after Dempster's rule has combined several
//   it discounts their combination, an approximation): the rising laser planes clear a parked car's cell over its
//   roof from far before the camera, nearer, sees the car under the band, and without this the
//   laser's earlier certainty (0.99) outweighs the camera's discounted frames until the car is
//   passed.
// - Camera frames are not independent evidence (stereo_independence, γ ∈ [0, 1]): consecutive
//   frames of one camera see the same scene through the same matcher, so its errors repeat, and
//   Dempster's rule turns a small occupied mass that a frame's error tail puts in front of a
//   facade into certainty after a few hundred frames. On the binary frame {F, O} every
//   non-dogmatic BBA is F^wF ⊕ O^wO (simple supports, wF = m(Ω)/(m(F)+m(Ω)), wO =
//   m(Ω)/(m(O)+m(Ω))) and Dempster's rule multiplies the weights. With γ < 1 each fused cell
//   keeps the camera's own occupied weight c (MapTile::camera); a frame whose stereo evidence has
//   occupied weight ws = wO(SG') (1 − m_SG'(O) when the camera gives no free evidence; with
//   stereo.model.free_space its free part multiplies like the laser's) makes it
//   c' = min(c, ws)·max(c, ws)^γ, and the cell's occupied weight
//   is multiplied by the laser's share of the evidence (wO(FG)/ws) and by c'/c. γ = 1 is Dempster's
//   rule (the seed's GG_{t−1} ⊕ FG, taken on the exact Dempster path, c untouched), γ = 0 Denœux's
//   cautious rule for the camera (idempotent: the camera's part of a cell is what its strongest
//   single frame said). Free weights and the laser's occupied weight still multiply (laser scans,
//   and laser against camera, are independent); the conflict test is unchanged, and a
//   re-initialised cell starts c again from the frame's camera evidence (1 without). The
//   stereo-only layer holds nothing but camera evidence: its cell's own occupied weight is c.
// - Tiles are visited in order and cells within a tile row by row, so the result is the same for
//   any thread count (the merge is serial).
#pragma once

#include <compare>
#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <span>
#include <vector>

#include "evigrid/bba.hpp"
#include "evigrid/geometry.hpp"
#include "evigrid/grid.hpp"
#include "evigrid/local_grid.hpp"

namespace evigrid {

/// World map tiling: the global resolution and the tile side in cells.
struct GlobalMapParams {
  double resolution_m = 0.4;  // [m] world cell side (default: the local grid's)
  int tile_cells = 128;       // cells per tile side (51.2 m at 0.4 m)
  friend bool operator==(const GlobalMapParams&, const GlobalMapParams&) = default;
};

/// The `grid` config section: the local grid and the global map tiling.
struct GridParams {
  LocalGridParams local;
  GlobalMapParams global;
  friend bool operator==(const GridParams&, const GridParams&) = default;
};

/// The `temporal` config section: the temporal merge.
struct TemporalParams {
  float mass_cap = 0.99F;            // m(F), m(O) ≤ mass_cap after every merge, in (0.5, 1]
  float conflict_threshold = 0.5F;   // K above this re-initialises the cell from the new evidence, [0, 1]
  float min_evidence = 1e-3F;        // local cells with 1 − m(Ω) ≤ this are not merged
  float hidden_decay = 0.5F;         // hidden belief lost per frame that looks at the cell and sees nothing, [0, 1]
  float stereo_independence = 1.0F;  // γ: 1 Dempster over camera frames, 0 the cautious rule, [0, 1]
  bool hidden_retracts_free = true;   // a hidden frame also discounts the free mass the cell already holds
  friend bool operator==(const TemporalParams&, const TemporalParams&) = default;
};

enum class MapLayer : std::uint8_t { kFused = 0, kLaser = 1, kStereo = 2 };

/// A world cell index (unbounded).
struct WorldCell {
  std::int64_t gx = 0;
  std::int64_t gy = 0;
  friend bool operator==(const WorldCell&, const WorldCell&) = default;
};

struct TileCoord {
  std::int32_t tx = 0;
  std::int32_t ty = 0;
  friend auto operator<=>(const TileCoord&, const TileCoord&) = default;
};

/// Tile arithmetic on the tiling alone (GlobalMap and LifelongLayer share it).
[[nodiscard]] TileCoord tile_of(WorldCell c, const GlobalMapParams& tiling);
[[nodiscard]] std::size_t index_in_tile(WorldCell c, const GlobalMapParams& tiling);
/// The world cell of a world point [m] (exact at borders, GridGeometry::axis_cell).
[[nodiscard]] WorldCell world_cell_of(double x_m, double y_m, const GlobalMapParams& tiling);

/// One tile: plain arrays of tile_cells² cells each, row-major.
struct MapTile {
  TileCoord coord;
  EvidenceGrid fused;   // GG, the fused global grid
  EvidenceGrid laser;   // laser-only global grid
  EvidenceGrid stereo;  // stereo-only global grid
  // Of the last fused update of each cell (0 until updated): the conflict split.
  std::vector<float> conflict_arrived;  // m_prev(F)·m_new(O)
  std::vector<float> conflict_left;     // m_prev(O)·m_new(F)
  // Belief that the cell holds structure outside the laser band (the hidden rule below), in [0, 1].
  std::vector<float> hidden;
  // Fused layer: the camera's occupied weight in the cell (stereo_independence below), in (0, 1];
  // 1 until a merge with γ < 1 gives it camera evidence.
  std::vector<float> camera;

  [[nodiscard]] EvidenceGrid& layer(MapLayer l);
  [[nodiscard]] const EvidenceGrid& layer(MapLayer l) const;
};

/// What one merge touched, in the order it touched it (tiles in TileCoord order, cells row by
/// row). Reused across merges: no allocation once its capacity has grown to a frame's size.
struct MergeReport {
  struct Cell {
    std::uint32_t tile_slot = 0;  // index into `tiles`
    std::uint32_t index = 0;      // cell index within the tile
    Bba evidence;                 // the new (resampled local) evidence N
    Bba combined;                 // the cell after the merge
    float arrived = 0.0F;         // P(F)·N(O)
    float left = 0.0F;            // P(O)·N(F)
    bool changed = false;         // re-initialised from N (K > threshold)
  };
  MapLayer layer = MapLayer::kFused;
  std::vector<TileCoord> tiles;  // tiles touched, ascending
  std::vector<Cell> cells;
  std::size_t changed_cells = 0;
  std::size_t tiles_created = 0;
  void clear();
};

/// The tiled world map. Tiles are created on first touch (a merge that writes into them) or by
/// insert_tile() (loading a saved map).
class GlobalMap {
 public:
  explicit GlobalMap(const GlobalMapParams& params = {});

  [[nodiscard]] const GlobalMapParams& params() const { return params_; }
  [[nodiscard]] std::size_t tile_count() const { return tiles_.size(); }
  /// Tile coordinates in iteration order (ascending).
  [[nodiscard]] std::vector<TileCoord> tile_coords() const;
  [[nodiscard]] const MapTile* find_tile(TileCoord c) const;
  [[nodiscard]] MapTile* find_tile(TileCoord c);
  /// The tile at c, created vacuous (conflicts 0) if absent.
  MapTile& insert_tile(TileCoord c);
  /// Visits every tile in ascending TileCoord order.
  template <class F>
  void for_each_tile(F&& f) const {
    for (const auto& [c, t] : tiles_) f(*t);
  }

  /// Geometry of a tile (frame kWorld) and cell arithmetic.
  [[nodiscard]] GridGeometry tile_geometry(TileCoord c) const;
  [[nodiscard]] WorldCell cell_of(double x_m, double y_m) const;
  [[nodiscard]] TileCoord tile_of(WorldCell c) const;
  [[nodiscard]] std::size_t index_in_tile(WorldCell c) const;
  /// The BBA of a world cell in one layer (vacuous where no tile exists).
  [[nodiscard]] Bba at(WorldCell c, MapLayer layer = MapLayer::kFused) const;

 private:
  GlobalMapParams params_;
  std::map<TileCoord, std::unique_ptr<MapTile>> tiles_;
};

/// Merges a local grid (vehicle frame, e.g. FG) into `layer` of the map with the vehicle pose at
/// the grid's time, by the rules at the top of this file. `report` is cleared and filled. The
/// conflict planes of a tile are written only for the fused layer.
/// `hidden` (empty, or local.cells() values) is the local hidden plane (sensor_fusion.hpp), used for
/// the fused layer only. `stereo_occ` (empty, or local.cells() values) is m(O) of the frame's SG'
/// that went into the fused `local`, for stereo_independence < 1 in the fused layer (without it the
/// fused layer combines by Dempster's rule); the stereo-only layer takes its evidence as the camera's.
/// `stereo_free` (empty, or local.cells() values) is m(F) of that SG' when the camera gives free
/// evidence too (stereo.model.free_space): the camera's occupied weight is then that of its simple
/// support, m(Ω)/(m(O) + m(Ω)) = 1 − m(O)/(1 − m(F)), not 1 − m(O).
void merge_into_global(GlobalMap& map, const EvidenceGrid& local, const Pose2& world_T_vehicle,
                       const TemporalParams& params, MapLayer layer, MergeReport& report,
                       std::span<const float> hidden = {}, std::span<const float> stereo_occ = {},
                       std::span<const float> stereo_free = {});

/// One cell of the temporal merge (exposed for tests and for the rules above): combines prior and
/// evidence, writes the result into `out` and returns whether the cell was re-initialised.
bool merge_cell(const Bba& prior, const Bba& evidence, const TemporalParams& params, Bba& out, float& arrived,
                float& left);

/// The same with the camera's part of the evidence: `stereo_occ` is the occupied part of the stereo
/// evidence combined into `evidence`, 1 − its occupied weight (m(O) when it has no m(F); 0: the
/// camera said nothing) and `camera_weight` the cell's camera
/// weight c, updated (rules above). With params.stereo_independence = 1 it is merge_cell() and c is
/// left alone.
bool merge_cell(const Bba& prior, const Bba& evidence, float stereo_occ, float& camera_weight,
                const TemporalParams& params, Bba& out, float& arrived, float& left);

/// The camera weight never goes below this (so that c'/c stays defined).
inline constexpr float kMinCameraWeight = 1e-20F;

/// Caps m(F) and m(O) at cap, moving the excess to m(Ω).
[[nodiscard]] Bba saturate(const Bba& m, float cap);

}  // namespace evigrid
