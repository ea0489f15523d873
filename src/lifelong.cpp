// The life-long layer (the seed's §II-E, Fig. 4): U/CF/CU/CO/FO per world cell with the
// accumulator and timeout scaled by vehicle speed. The rules are documented in lifelong.hpp.
#include "evigrid/lifelong.hpp"

#include <algorithm>
#include <cmath>

#include "evigrid/alloc_tag.hpp"

namespace evigrid {

namespace {

enum class Observation : std::uint8_t { kNone, kFree, kOccupied };

Observation classify(const Bba& m, float min_mass) {
  if (m.occ > m.free && m.occ >= min_mass) return Observation::kOccupied;
  if (m.free > m.occ && m.free >= min_mass) return Observation::kFree;
  return Observation::kNone;
}

std::int64_t timeout_us(const LifelongParams& p) { return seconds_to_micros(p.timeout_s).count(); }

// The state with its pending timeout applied (FO never times out; CU and U are final).
LifelongState timed_out(LifelongState s, std::int64_t age_us, std::int64_t limit_us) {
  if (age_us < limit_us) return s;
  if (s == LifelongState::kCF) return LifelongState::kCU;
  if (s == LifelongState::kCO) return LifelongState::kU;
  return s;
}

}  // namespace

LifelongLayer::LifelongLayer(const GlobalMapParams& tiling) : tiling_(tiling) {}

std::vector<TileCoord> LifelongLayer::tile_coords() const {
  std::vector<TileCoord> out;
  out.reserve(tiles_.size());
  for (const auto& [c, t] : tiles_) out.push_back(c);
  return out;
}

const LifelongTile* LifelongLayer::find_tile(TileCoord c) const {
  const auto it = tiles_.find(c);
  return it == tiles_.end() ? nullptr : it->second.get();
}

LifelongTile* LifelongLayer::find_tile(TileCoord c) {
  const auto it = tiles_.find(c);
  return it == tiles_.end() ? nullptr : it->second.get();
}

LifelongTile& LifelongLayer::insert_tile(TileCoord c) {
  const MapGrowthScope growth;  // the map node and the tile's arrays
  auto& slot = tiles_[c];
  if (!slot) {
    auto t = std::make_unique<LifelongTile>();
    t->coord = c;
    const std::size_t n = static_cast<std::size_t>(tiling_.tile_cells) * static_cast<std::size_t>(tiling_.tile_cells);
    t->state.assign(n, static_cast<std::uint8_t>(LifelongState::kU));
    t->accumulator_s.assign(n, 0.0F);
    t->last_update_us.assign(n, 0);
    t->last_clock_us.assign(n, 0);
    slot = std::move(t);
  }
  return *slot;
}

LifelongState LifelongLayer::effective_state(const LifelongTile& tile, std::size_t index,
                                             const LifelongParams& params) const {
  return timed_out(static_cast<LifelongState>(tile.state[index]), clock_.timeout_clock_us - tile.last_clock_us[index],
                   timeout_us(params));
}

LifelongState LifelongLayer::state_at(WorldCell c, const LifelongParams& params) const {
  const LifelongTile* t = find_tile(tile_of(c, tiling_));
  return t == nullptr ? LifelongState::kU : effective_state(*t, index_in_tile(c, tiling_), params);
}

void LifelongLayer::apply_timeouts(const LifelongParams& params) {
  for (auto& [c, t] : tiles_) {
    for (std::size_t i = 0; i < t->state.size(); ++i) {
      const auto before = static_cast<LifelongState>(t->state[i]);
      const LifelongState after = effective_state(*t, i, params);
      if (after != before) {
        t->state[i] = static_cast<std::uint8_t>(after);
        if (after == LifelongState::kU) t->accumulator_s[i] = 0.0F;
      }
    }
  }
}

void LifelongLayer::update(const MergeReport& report, Timestamp t, double speed_mps, const LifelongParams& params) {
  const std::int64_t now_us = to_micros(t);
  double dt_s = 0.0;
  if (clock_.started) {
    dt_s = std::clamp(static_cast<double>(now_us - clock_.last_update_us) * 1e-6, 0.0, params.max_slot_s);
  }
  clock_.started = true;
  clock_.last_update_us = now_us;
  // Speed factor: 0 standing still, 1 at or above the reference speed.
  const double speed_factor =
      params.reference_speed_mps > 0.0 ? std::min(1.0, std::abs(speed_mps) / params.reference_speed_mps) : 1.0;
  const double timeout_rate = std::max(speed_factor, params.timeout_min_rate);
  clock_.timeout_clock_us += seconds_to_micros(dt_s * timeout_rate).count();
  const std::int64_t limit_us = timeout_us(params);
  const std::int64_t max_cell_gap_us = seconds_to_micros(params.max_cell_gap_s).count();
  const auto accumulator = static_cast<float>(params.accumulator_s);
  const auto release = static_cast<float>(params.release_s);

  LifelongTile* tile = nullptr;
  std::uint32_t tile_slot = 0xFFFFFFFFU;
  for (const MergeReport::Cell& cell : report.cells) {
    const Observation obs = classify(cell.combined, params.min_mass);
    if (obs == Observation::kNone) continue;
    if (cell.tile_slot != tile_slot || tile == nullptr) {
      tile_slot = cell.tile_slot;
      tile = &insert_tile(report.tiles[cell.tile_slot]);
    }
    const std::size_t i = cell.index;
    auto state = timed_out(static_cast<LifelongState>(tile->state[i]), clock_.timeout_clock_us - tile->last_clock_us[i],
                           limit_us);
    float acc = state == LifelongState::kU ? 0.0F : tile->accumulator_s[i];
    // Observed time since this cell's previous observation (0 at its first), capped at max_cell_gap_s.
    const std::int64_t previous_us = tile->last_update_us[i];
    const std::int64_t gap_us =
        previous_us == 0 ? 0 : std::clamp<std::int64_t>(now_us - previous_us, 0, max_cell_gap_us);
    const double gap_s = static_cast<double>(gap_us) * 1e-6;
    if (obs == Observation::kOccupied) {
      if (state == LifelongState::kFO) {
        acc = 0.0F;  // contrary count restarts
      } else {
        // No reset when the temporal merge re-initialises the cell as "arrived": a wall-edge cell
        // whose laser hit lands in it one scan and in its neighbour the next flips free/occupied
        // with a conflict each time, and a reset there kept static edges from ever becoming FO
        // (they timed out to U). A count left by something that passed earlier has already decayed
        // during the free frames in between (accumulator_decay).
        state = LifelongState::kCO;
        acc += static_cast<float>(gap_s * speed_factor);
        if (acc >= accumulator) {
          state = LifelongState::kFO;
          acc = 0.0F;
        }
      }
    } else {  // free
      if (state == LifelongState::kFO) {
        acc += static_cast<float>(gap_s);
        if (acc >= release) {
          state = LifelongState::kCF;
          acc = 0.0F;
        }
      } else {
        state = LifelongState::kCF;
        acc = std::max(0.0F, acc - static_cast<float>(gap_s * params.accumulator_decay));
      }
    }
    tile->state[i] = static_cast<std::uint8_t>(state);
    tile->accumulator_s[i] = acc;
    tile->last_update_us[i] = now_us;
    tile->last_clock_us[i] = clock_.timeout_clock_us;
  }
}

}  // namespace evigrid
