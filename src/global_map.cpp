// The tiled global map and the temporal merge GG_t = GG_{t−1} ⊕ FG (the seed's Eq. 12) with the
// saturation bound and conflict-driven re-initialisation documented in global_map.hpp.
#include "evigrid/global_map.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <span>

#include "evigrid/alloc_tag.hpp"
#include "evigrid/sensor_fusion.hpp"

namespace evigrid {

namespace {

std::int64_t floor_div(std::int64_t a, std::int64_t b) {
  const std::int64_t q = a / b;
  return (a % b != 0 && (a < 0) != (b < 0)) ? q - 1 : q;
}

}  // namespace

EvidenceGrid& MapTile::layer(MapLayer l) {
  switch (l) {
    case MapLayer::kLaser:
      return laser;
    case MapLayer::kStereo:
      return stereo;
    case MapLayer::kFused:
      break;
  }
  return fused;
}

const EvidenceGrid& MapTile::layer(MapLayer l) const { return const_cast<MapTile&>(*this).layer(l); }

void MergeReport::clear() {
  tiles.clear();
  cells.clear();
  changed_cells = 0;
  tiles_created = 0;
}

GlobalMap::GlobalMap(const GlobalMapParams& params) : params_(params) {}

std::vector<TileCoord> GlobalMap::tile_coords() const {
  std::vector<TileCoord> out;
  out.reserve(tiles_.size());
  for (const auto& [c, t] : tiles_) out.push_back(c);
  return out;
}

const MapTile* GlobalMap::find_tile(TileCoord c) const {
  const auto it = tiles_.find(c);
  return it == tiles_.end() ? nullptr : it->second.get();
}

MapTile* GlobalMap::find_tile(TileCoord c) {
  const auto it = tiles_.find(c);
  return it == tiles_.end() ? nullptr : it->second.get();
}

MapTile& GlobalMap::insert_tile(TileCoord c) {
  const MapGrowthScope growth;  // the map node and the tile's planes
  auto& slot = tiles_[c];
  if (!slot) {
    auto t = std::make_unique<MapTile>();
    t->coord = c;
    const GridGeometry g = tile_geometry(c);
    t->fused = EvidenceGrid(g);
    t->laser = EvidenceGrid(g);
    t->stereo = EvidenceGrid(g);
    t->conflict_arrived.assign(g.cells(), 0.0F);
    t->conflict_left.assign(g.cells(), 0.0F);
    t->hidden.assign(g.cells(), 0.0F);
    t->camera.assign(g.cells(), 1.0F);
    slot = std::move(t);
  }
  return *slot;
}

GridGeometry GlobalMap::tile_geometry(TileCoord c) const {
  const double side_m = params_.tile_cells * params_.resolution_m;
  return GridGeometry{params_.resolution_m, c.tx * side_m, c.ty * side_m, params_.tile_cells, params_.tile_cells,
                      Frame::kWorld};
}

TileCoord tile_of(WorldCell c, const GlobalMapParams& tiling) {
  return TileCoord{static_cast<std::int32_t>(floor_div(c.gx, tiling.tile_cells)),
                   static_cast<std::int32_t>(floor_div(c.gy, tiling.tile_cells))};
}

std::size_t index_in_tile(WorldCell c, const GlobalMapParams& tiling) {
  const std::int64_t n = tiling.tile_cells;
  const std::int64_t lx = c.gx - floor_div(c.gx, n) * n;
  const std::int64_t ly = c.gy - floor_div(c.gy, n) * n;
  return static_cast<std::size_t>(ly * n + lx);
}

WorldCell world_cell_of(double x_m, double y_m, const GlobalMapParams& tiling) {
  return WorldCell{GridGeometry::axis_cell(x_m, 0.0, tiling.resolution_m),
                   GridGeometry::axis_cell(y_m, 0.0, tiling.resolution_m)};
}

WorldCell GlobalMap::cell_of(double x_m, double y_m) const { return world_cell_of(x_m, y_m, params_); }
TileCoord GlobalMap::tile_of(WorldCell c) const { return evigrid::tile_of(c, params_); }
std::size_t GlobalMap::index_in_tile(WorldCell c) const { return evigrid::index_in_tile(c, params_); }

Bba GlobalMap::at(WorldCell c, MapLayer layer) const {
  const MapTile* t = find_tile(tile_of(c));
  return t == nullptr ? kVacuous : t->layer(layer).at(index_in_tile(c));
}

Bba saturate(const Bba& m, float cap) {
  Bba s = m;
  if (s.free > cap) {
    s.omega += s.free - cap;
    s.free = cap;
  }
  if (s.occ > cap) {
    s.omega += s.occ - cap;
    s.occ = cap;
  }
  return s;
}

bool merge_cell(const Bba& prior, const Bba& evidence, const TemporalParams& params, Bba& out, float& arrived,
                float& left) {
  arrived = conflict_free_occ(prior, evidence);
  left = conflict_occ_free(prior, evidence);
  const Combination d = dempster(prior, evidence);  // K = 1 gives conflict 1 (bba.hpp)
  if (d.conflict > params.conflict_threshold || d.conflict >= 1.0F) {
    // Something arrived or left: the old belief is stale, start again from the observation.
    out = saturate(evidence, params.mass_cap);
    return true;
  }
  out = saturate(d.m, params.mass_cap);
  return false;
}

bool merge_cell(const Bba& prior, const Bba& evidence, float stereo_occ, float& camera_weight,
                const TemporalParams& params, Bba& out, float& arrived, float& left) {
  // The conflict test, the re-initialisation and Dempster's rule are the plain merge's.
  const bool changed = merge_cell(prior, evidence, params, out, arrived, left);
  const float gamma = params.stereo_independence;
  if (!(gamma < 1.0F)) return changed;  // Dempster's rule: no camera weight kept
  const bool camera = stereo_occ > 0.0F && stereo_occ < 1.0F;
  const float w_stereo = camera ? 1.0F - stereo_occ : 1.0F;
  if (changed) {
    camera_weight = w_stereo;  // the cell starts again from this frame's camera evidence
    return true;
  }
  // Weights need m(Ω) > 0 on both sides (a dogmatic BBA has no simple-support decomposition);
  // without camera evidence, or without weights, Dempster's result stands.
  if (!camera || !(prior.omega > 0.0F) || !(evidence.omega > 0.0F)) return false;
  const auto free_weight = [](const Bba& m) { return m.omega / (m.free + m.omega); };
  const auto occ_weight = [](const Bba& m) { return m.omega / (m.occ + m.omega); };
  // The evidence's occupied weight is the laser's times the camera's (Dempster in weights).
  const float w_laser = std::min(1.0F, occ_weight(evidence) / w_stereo);
  // The camera's weight in the cell: the strongest frame's (γ = 0) up to the product of all (γ = 1).
  const float c = std::max(camera_weight, kMinCameraWeight);
  const float lo = std::min(c, w_stereo);
  const float c_new = std::max(gamma > 0.0F ? lo * std::pow(std::max(c, w_stereo), gamma) : lo, kMinCameraWeight);
  const float w_occ = occ_weight(prior) * w_laser * (c_new / c);
  const float w_free = free_weight(prior) * free_weight(evidence);
  // F^w_free ⊕ O^w_occ.
  const float kept = 1.0F - (1.0F - w_free) * (1.0F - w_occ);
  if (!(kept > 0.0F)) return false;
  camera_weight = c_new;
  out = saturate(Bba{0.0F, (1.0F - w_free) * w_occ / kept, w_free * (1.0F - w_occ) / kept, w_free * w_occ / kept},
                 params.mass_cap);
  return false;
}

namespace {

// The local cells [ix0, ix1] × [iy0, iy1] that hold evidence (min_evidence), or false when none
// does: the merge only visits world cells over that box.
bool evidence_box(const EvidenceGrid& local, float min_evidence, int& ix0, int& ix1, int& iy0, int& iy1) {
  const GridGeometry& g = local.geometry();
  const std::span<const float> omega = local.omega();
  const float limit = 1.0F - min_evidence;
  ix0 = g.width;
  ix1 = -1;
  iy0 = g.height;
  iy1 = -1;
  for (int iy = 0; iy < g.height; ++iy) {
    const float* row = omega.data() + static_cast<std::size_t>(iy) * static_cast<std::size_t>(g.width);
    int first = -1;
    int last = -1;
    for (int ix = 0; ix < g.width; ++ix) {
      if (row[ix] < limit) {
        if (first < 0) first = ix;
        last = ix;
      }
    }
    if (first < 0) continue;
    iy0 = std::min(iy0, iy);
    iy1 = iy;
    ix0 = std::min(ix0, first);
    ix1 = std::max(ix1, last);
  }
  return ix1 >= 0;
}

// Narrows [lo, hi] to the t for which a + t·d lies in [b0, b1] (widened by one step each side, the
// exact test is done per cell).
void narrow(double a, double d, double b0, double b1, std::int64_t& lo, std::int64_t& hi) {
  if (std::abs(d) < 1e-12) {
    if (a < b0 || a > b1) hi = lo - 1;
    return;
  }
  double t0 = (b0 - a) / d;
  double t1 = (b1 - a) / d;
  if (t0 > t1) std::swap(t0, t1);
  lo = std::max(lo, static_cast<std::int64_t>(std::floor(t0)) - 1);
  hi = std::min(hi, static_cast<std::int64_t>(std::ceil(t1)) + 1);
}

}  // namespace

void merge_into_global(GlobalMap& map, const EvidenceGrid& local, const Pose2& world_T_vehicle,
                       const TemporalParams& params, MapLayer layer, MergeReport& report,
                       std::span<const float> hidden, std::span<const float> stereo_occ,
                       std::span<const float> stereo_free) {
  const bool with_hidden = layer == MapLayer::kFused;
  const bool hidden_given = with_hidden && hidden.size() == local.cells();
  const bool camera_rule = params.stereo_independence < 1.0F;
  const bool stereo_given = camera_rule && layer == MapLayer::kFused && stereo_occ.size() == local.cells();
  const bool stereo_layer = camera_rule && layer == MapLayer::kStereo;
  const bool stereo_free_given = stereo_given && stereo_free.size() == local.cells();
  // The occupied part of camera evidence {F: free, O: occ, Ω}: 1 − m(Ω)/(m(O) + m(Ω)), with m(∅) = 0.
  const auto occupied_part = [](float occ, float free) {
    if (!(free > 0.0F)) return occ;
    return free < 1.0F ? occ / (1.0F - free) : 0.0F;
  };
  report.clear();
  report.layer = layer;
  const GridGeometry& lg = local.geometry();
  if (lg.cells() == 0) return;
  int bx0 = 0;
  int bx1 = 0;
  int by0 = 0;
  int by1 = 0;
  if (!evidence_box(local, params.min_evidence, bx0, bx1, by0, by1)) return;
  const GlobalMapParams& mp = map.params();
  const double res = mp.resolution_m;
  const double c = std::cos(world_T_vehicle.yaw_rad);
  const double s = std::sin(world_T_vehicle.yaw_rad);
  const double tx_w = world_T_vehicle.x_m;
  const double ty_w = world_T_vehicle.y_m;

  // The evidence box in the vehicle frame and its world bounding box.
  const double lx0 = lg.origin_x_m + bx0 * lg.resolution_m;
  const double ly0 = lg.origin_y_m + by0 * lg.resolution_m;
  const double lx1 = lg.origin_x_m + (bx1 + 1) * lg.resolution_m;
  const double ly1 = lg.origin_y_m + (by1 + 1) * lg.resolution_m;
  double min_x = std::numeric_limits<double>::infinity();
  double min_y = min_x;
  double max_x = -min_x;
  double max_y = -min_x;
  for (const double lx : {lx0, lx1}) {
    for (const double ly : {ly0, ly1}) {
      const double wx = tx_w + c * lx - s * ly;
      const double wy = ty_w + s * lx + c * ly;
      min_x = std::min(min_x, wx);
      max_x = std::max(max_x, wx);
      min_y = std::min(min_y, wy);
      max_y = std::max(max_y, wy);
    }
  }
  if (!std::isfinite(min_x) || !std::isfinite(min_y) || !std::isfinite(max_x) || !std::isfinite(max_y)) return;
  const WorldCell lo = map.cell_of(min_x, min_y);
  const WorldCell hi = map.cell_of(max_x, max_y);
  const TileCoord tlo = map.tile_of(lo);
  const TileCoord thi = map.tile_of(hi);
  const std::int64_t n = mp.tile_cells;
  const float omega_limit = 1.0F - params.min_evidence;
  const std::span<const float> local_omega = local.omega();
  // Moving one world cell along x moves the centre by R(yaw)ᵀ·(res, 0) in the vehicle frame.
  const double step_lx = c * res;
  const double step_ly = -s * res;

  for (std::int32_t tx = tlo.tx; tx <= thi.tx; ++tx) {
    for (std::int32_t ty = tlo.ty; ty <= thi.ty; ++ty) {
      const TileCoord tc{tx, ty};
      MapTile* tile = map.find_tile(tc);
      bool listed = false;
      const std::int64_t gx0 = std::max<std::int64_t>(lo.gx, std::int64_t{tx} * n);
      const std::int64_t gx1 = std::min<std::int64_t>(hi.gx, std::int64_t{tx} * n + n - 1);
      const std::int64_t gy0 = std::max<std::int64_t>(lo.gy, std::int64_t{ty} * n);
      const std::int64_t gy1 = std::min<std::int64_t>(hi.gy, std::int64_t{ty} * n + n - 1);
      for (std::int64_t gy = gy0; gy <= gy1; ++gy) {
        const double wy = (static_cast<double>(gy) + 0.5) * res - ty_w;
        // Vehicle-frame centre of world cell gx = 0 on this row; the cells whose centre can fall
        // in the evidence box form one interval of gx.
        const double wx_origin = 0.5 * res - tx_w;
        const double ax = c * wx_origin + s * wy;
        const double ay = -s * wx_origin + c * wy;
        std::int64_t row_lo = gx0;
        std::int64_t row_hi = gx1;
        narrow(ax, step_lx, lx0, lx1, row_lo, row_hi);
        narrow(ay, step_ly, ly0, ly1, row_lo, row_hi);
        for (std::int64_t gx = row_lo; gx <= row_hi; ++gx) {
          const double wx = (static_cast<double>(gx) + 0.5) * res - tx_w;
          // World cell centre in the vehicle frame: R(yaw)ᵀ·(w − t).
          const auto lc = lg.cell_of(c * wx + s * wy, -s * wx + c * wy);
          if (!lc) continue;
          const std::size_t li = lg.index(*lc);
          if (!(local_omega[li] < omega_limit)) continue;
          Bba ev = local.at(li);
          // The camera's occupied mass in this evidence (before the hidden rule touches its free mass).
          const float camera_occ =
              stereo_given ? occupied_part(stereo_occ[li], stereo_free_given ? stereo_free[li] : 0.0F)
                           : (stereo_layer ? occupied_part(ev.occ, ev.free + ev.empty) : 0.0F);
          if (tile == nullptr) {
            tile = &map.insert_tile(tc);
            ++report.tiles_created;
          }
          if (!listed) {
            report.tiles.push_back(tc);
            listed = true;
          }
          const std::size_t ti = static_cast<std::size_t>((gy - std::int64_t{ty} * n) * n + (gx - std::int64_t{tx} * n));
          EvidenceGrid& g = tile->layer(layer);
          Bba prior = g.at(ti);
          MergeReport::Cell cell;
          cell.tile_slot = static_cast<std::uint32_t>(report.tiles.size() - 1);
          cell.index = static_cast<std::uint32_t>(ti);
          if (with_hidden) {
            float& h = tile->hidden[ti];
            if (hidden_given && hidden[li] > 0.0F) {
              h = 1.0F - (1.0F - h) * (1.0F - std::min(hidden[li], 1.0F));
              if (params.hidden_retracts_free) prior = discount_free_by_hidden(prior, hidden[li]);
            } else if (hidden_given && hidden[li] == 0.0F) {
              h *= 1.0F - params.hidden_decay;
            }
            ev = discount_free_by_hidden(ev, h);
          }
          cell.evidence = ev;
          // The camera's weight in the cell: a plane of the fused layer; the stereo-only layer holds
          // nothing but camera evidence, so its own occupied weight is that.
          float stereo_weight = stereo_layer ? prior.omega / (prior.occ + prior.omega) : 1.0F;
          float& camera_weight = layer == MapLayer::kFused ? tile->camera[ti] : stereo_weight;
          cell.changed = merge_cell(prior, ev, camera_occ, camera_weight, params, cell.combined, cell.arrived, cell.left);
          g.set(ti, cell.combined);
          if (with_hidden && cell.changed && !(ev.occ > 0.0F)) tile->hidden[ti] = 0.0F;
          if (layer == MapLayer::kFused) {
            tile->conflict_arrived[ti] = cell.arrived;
            tile->conflict_left[ti] = cell.left;
          }
          if (cell.changed) ++report.changed_cells;
          report.cells.push_back(cell);
        }
      }
    }
  }
}

}  // namespace evigrid
