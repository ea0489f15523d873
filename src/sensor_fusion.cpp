// Local sensor fusion: the stereo discount by distance (the seed's Eq. 8) and FG = LG ⊕ SG'
// (Eqs. 9–11) through the grid fusion kernel.
#include "evigrid/sensor_fusion.hpp"

#include <algorithm>
#include <cmath>

#include "evigrid/bba.hpp"
#include "evigrid/fusion_kernel.hpp"

namespace evigrid {

float stereo_discount_alpha(double distance_m, const FusionParams& p) {
  const double a = distance_m > 0.0 ? p.full_confidence_range_m / distance_m : p.max_alpha;
  return static_cast<float>(std::clamp(a, p.min_alpha, p.max_alpha));
}

void stereo_discount_table(const GridGeometry& g, double sensor_x_m, double sensor_y_m, const FusionParams& p,
                           std::span<float> alpha) {
  for (int iy = 0; iy < g.height; ++iy) {
    const double dy = g.centre_y(iy) - sensor_y_m;
    for (int ix = 0; ix < g.width; ++ix) {
      const double dx = g.centre_x(ix) - sensor_x_m;
      alpha[g.index(CellIndex{ix, iy})] = stereo_discount_alpha(std::hypot(dx, dy), p);
    }
  }
}

void discount_stereo_by_distance(EvidenceGrid& sg, std::span<const float> alpha) {
  const std::size_t n = std::min(sg.cells(), alpha.size());
  for (std::size_t i = 0; i < n; ++i) sg.set(i, discount(sg.at(i), alpha[i]));
}

void discount_stereo_by_distance(const EvidenceGrid& sg, double sensor_x_m, double sensor_y_m, const FusionParams& p,
                                 EvidenceGrid& out, std::span<float> alpha_scratch) {
  out = sg;  // reallocates only when the geometry differs
  if (alpha_scratch.size() >= sg.cells()) {
    const std::span<float> alpha = alpha_scratch.first(sg.cells());
    stereo_discount_table(sg.geometry(), sensor_x_m, sensor_y_m, p, alpha);
    discount_stereo_by_distance(out, alpha);
    return;
  }
  // No table space: the same law cell by cell.
  const GridGeometry& g = sg.geometry();
  for (int iy = 0; iy < g.height; ++iy) {
    for (int ix = 0; ix < g.width; ++ix) {
      const std::size_t i = g.index(CellIndex{ix, iy});
      const double d = std::hypot(g.centre_x(ix) - sensor_x_m, g.centre_y(iy) - sensor_y_m);
      out.set(i, discount(out.at(i), stereo_discount_alpha(d, p)));
    }
  }
}

void fuse_laser_stereo(const EvidenceGrid& lg, const EvidenceGrid& sg_discounted, EvidenceGrid& fg,
                       std::span<float> conflict) {
  fuse_dempster(lg, sg_discounted, fg, conflict);
}

Bba discount_free_by_hidden(const Bba& m, float hidden) {
  const float h = std::clamp(hidden, 0.0F, 1.0F);
  if (!(h > 0.0F)) return m;
  Bba out = m;
  out.free = (1.0F - h) * m.free;
  out.omega = m.omega + (m.free - out.free);
  return out;
}

void fuse_laser_stereo(const EvidenceGrid& lg, const EvidenceGrid& sg_discounted,
                       std::span<const float> hidden_discounted, EvidenceGrid& fg, std::span<float> conflict) {
  fuse_dempster(lg, sg_discounted, fg, conflict);
  const std::size_t n = std::min(hidden_discounted.size(), lg.cells());
  for (std::size_t i = 0; i < n; ++i) {
    const float h = hidden_discounted[i];
    if (!(h > 0.0F)) continue;
    const Combination c = dempster(discount_free_by_hidden(lg.at(i), h), sg_discounted.at(i));
    fg.set(i, c.m);
    if (i < conflict.size()) conflict[i] = c.conflict;
  }
}

}  // namespace evigrid
