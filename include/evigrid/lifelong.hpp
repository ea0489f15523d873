// The life-long layer (the seed's §II-E, Fig. 4): per world cell a high-level state, U, CF, CU,
// CO or FO, an accumulator and the time of the last update, driven by the fused global map.
// Same tiling as GlobalMap (TileCoord, index in tile), tiles created on first observation.
//
// Rules (decided here, pinned by tests/core/test_lifelong.cpp). An update receives the fused
// MergeReport of one frame, the frame time t and the vehicle speed v. The layer's slot length is
// dt = t − t_previous_update, clamped to [0, max_slot_s] (0 at the first update); it drives the
// timeout clock. Speed factor s(v) = min(1, |v| / reference_speed_mps): 0 standing still, 1 at or
// above the reference speed.
// - Observation of a touched cell, from its combined (post-merge) BBA: "occupied" when
//   m(O) > m(F) and m(O) ≥ min_mass; "free" when m(F) > m(O) and m(F) ≥ min_mass; otherwise
//   no information (the cell is left as it is).
// - Observed time: an observation of a cell counts the time since that cell's previous
//   observation (occupied or free, last_update_us): g = min(t − t_cell_previous, max_cell_gap_s),
//   0 at its first. So a cell counts the time it was in view, not the number of frame units that
//   touched it: the fused map holds a cell only in the units whose sensor saw it (on the default
//   drive the right facade only in about 2 units of 3), and counting the unit slot gave a facade
//   seen occupied for 1.6 s only 1.25 s. A cell unseen for longer than max_cell_gap_s (out of
//   view) is credited max_cell_gap_s, not the time it was away.
// - Occupied: U/CF/CU → CO; CO: accumulator += g·s(v) and, once accumulator ≥ accumulator_s,
//   → FO (accumulator restarts at 0, now counting contrary evidence); FO: contrary count → 0.
//   So the accumulator counts speed-scaled seconds of observed occupation: standing still it does
//   not advance, and a waiting pedestrian beside a stopped vehicle never becomes FO. A
//   re-initialised ("arrived") cell keeps its count: only the decay below lowers it, so a wall edge
//   that flips between hit and crossed from scan to scan still becomes FO.
// - Free: U/CU/CF → CF; CO → CF; in both the accumulator decays, −= g·accumulator_decay (floor
//   0), so a wall-edge cell that flickers keeps most of its count while a cell a pedestrian
//   crossed returns to 0. FO: contrary count += g (observed time, not speed-scaled: a parked car
//   that drives off while the vehicle waits must still be released); once ≥ release_s → CF with
//   accumulator 0 (the paper's dashed corrective arrows).
// - Timeout (lazy): the layer keeps a timeout clock advancing by dt·max(s(v), timeout_min_rate).
//   A CF cell whose last observation is older than timeout_s on that clock reads CU; a CO cell
//   reads U (accumulator 0). FO never times out. effective_state() applies this on read;
//   apply_timeouts() writes it into the stored planes (same result, for saving and outputs).
// - A cell observed again first has its timeout applied, then the transition above.
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <vector>

#include "evigrid/global_map.hpp"
#include "evigrid/time.hpp"

namespace evigrid {

/// As stored (lifelong.png, map files): 0 U, 1 CF, 2 CU, 3 CO, 4 FO.
enum class LifelongState : std::uint8_t { kU = 0, kCF = 1, kCU = 2, kCO = 3, kFO = 4 };

/// The `lifelong` config section.
struct LifelongParams {
  double accumulator_s = 1.5;          // [s at full speed factor] CO time before FO (seed: 8 slots)
  double accumulator_decay = 1.0;      // [1/s] accumulator decrease per second of free evidence
  double release_s = 0.5;              // [s] free evidence on an FO cell before it returns to CF
  double timeout_s = 3.0;              // [s on the timeout clock] CF → CU, CO → U without news
  double timeout_min_rate = 0.25;      // timeout clock rate standing still, in [0, 1]
  double reference_speed_mps = 3.0;    // [m/s] speed at which the speed factor reaches 1
  double max_slot_s = 0.5;             // [s] longest slot one update counts (gaps in the data)
  double max_cell_gap_s = 0.25;        // [s] longest time one observation of a cell counts (g above)
  float min_mass = 0.5F;               // mass the winning hypothesis needs to count as observed
  friend bool operator==(const LifelongParams&, const LifelongParams&) = default;
};

/// Plain arrays of tile_cells² each, row-major as the map tiles.
struct LifelongTile {
  TileCoord coord;
  std::vector<std::uint8_t> state;            // LifelongState as stored (timeouts possibly pending)
  std::vector<float> accumulator_s;           // CO: occupation count; FO: contrary count; else decaying
  std::vector<std::int64_t> last_update_us;   // time of the last observation (0: never)
  std::vector<std::int64_t> last_clock_us;    // timeout clock at the last observation
};

/// The layer's clocks (saved with the map so that a continued run behaves as an uninterrupted one).
struct LifelongClock {
  bool started = false;            // false until the first update
  std::int64_t last_update_us = 0; // time of the last update()
  std::int64_t timeout_clock_us = 0;
  friend bool operator==(const LifelongClock&, const LifelongClock&) = default;
};

class LifelongLayer {
 public:
  explicit LifelongLayer(const GlobalMapParams& tiling = {});

  [[nodiscard]] const GlobalMapParams& tiling() const { return tiling_; }
  /// One frame: `report` is the fused merge of that frame (merge_into_global, MapLayer::kFused).
  void update(const MergeReport& report, Timestamp t, double speed_mps, const LifelongParams& params);

  /// The state of a cell with its timeout applied (U where no tile exists).
  [[nodiscard]] LifelongState effective_state(const LifelongTile& tile, std::size_t index,
                                              const LifelongParams& params) const;
  [[nodiscard]] LifelongState state_at(WorldCell c, const LifelongParams& params) const;
  /// Writes every pending timeout into the stored planes.
  void apply_timeouts(const LifelongParams& params);

  [[nodiscard]] std::size_t tile_count() const { return tiles_.size(); }
  [[nodiscard]] std::vector<TileCoord> tile_coords() const;
  [[nodiscard]] const LifelongTile* find_tile(TileCoord c) const;
  [[nodiscard]] LifelongTile* find_tile(TileCoord c);
  /// The tile at c, created all-U if absent (loading, or first observation).
  LifelongTile& insert_tile(TileCoord c);
  template <class F>
  void for_each_tile(F&& f) const {
    for (const auto& [c, t] : tiles_) f(*t);
  }

  [[nodiscard]] const LifelongClock& clock() const { return clock_; }
  void set_clock(const LifelongClock& c) { clock_ = c; }

 private:
  GlobalMapParams tiling_;
  LifelongClock clock_;
  std::map<TileCoord, std::unique_ptr<LifelongTile>> tiles_;
};

}  // namespace evigrid
