// The evidential laser model (Moras et al.; the seed's Eq. 1): scan → local laser grid LG by ray
// casting on the ground plane. The rules are documented in laser_model.hpp.
#include "evigrid/laser_model.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "evigrid/ldmrs_geometry.hpp"

namespace evigrid {

namespace {

bool rejected_by_flags(std::uint8_t flags, const LaserModelParams& p) {
  return ((p.reject_ground && (flags & kPointGround) != 0) || (p.reject_clutter && (flags & kPointClutter) != 0) ||
          (p.reject_dirt && (flags & kPointDirt) != 0) ||
          (p.reject_transparent && (flags & kPointTransparent) != 0));
}

// Clips the segment a→b (in cell units, grid [0, w] × [0, h]) to the grid (Liang–Barsky).
// Returns false when it misses the grid; t0/t1 are the kept parameter range.
bool clip_segment(double ax, double ay, double bx, double by, double w, double h, double& t0, double& t1) {
  t0 = 0.0;
  t1 = 1.0;
  const double dx = bx - ax;
  const double dy = by - ay;
  const double p[4] = {-dx, dx, -dy, dy};
  const double q[4] = {ax, w - ax, ay, h - ay};
  for (int i = 0; i < 4; ++i) {
    if (p[i] == 0.0) {
      if (q[i] < 0.0) return false;
      continue;
    }
    const double r = q[i] / p[i];
    if (p[i] < 0.0) {
      t0 = std::max(t0, r);
    } else {
      t1 = std::min(t1, r);
    }
    if (t0 > t1) return false;
  }
  return true;
}

int clamp_cell(double u, int n) { return std::clamp(static_cast<int>(std::floor(u)), 0, n - 1); }

// Marks free the cells a ray crosses (exact traversal, Amanatides & Woo 1987), in cell units
// (u = (x − origin_x)/res), stopping before the first cell hit in this scan. For a ray that ends
// in an impact the impact cell is hit, so the traversal always stops there at the latest; for a
// max-range ray the end cell itself is included.
void cast_free(const LaserGridScratch::Ray& r, const GridGeometry& g, std::uint32_t epoch,
               LaserGridScratch& s, EvidenceGrid& out, Bba free_bba) {
  const double res = g.resolution_m;
  const double ax = (r.x0_m - g.origin_x_m) / res;
  const double ay = (r.y0_m - g.origin_y_m) / res;
  const double bx = (r.x1_m - g.origin_x_m) / res;
  const double by = (r.y1_m - g.origin_y_m) / res;
  double t0 = 0.0;
  double t1 = 1.0;
  if (!clip_segment(ax, ay, bx, by, g.width, g.height, t0, t1)) return;
  const double dx = bx - ax;
  const double dy = by - ay;
  const double sx = ax + t0 * dx;
  const double sy = ay + t0 * dy;
  const double ex = ax + t1 * dx;
  const double ey = ay + t1 * dy;
  int ix = clamp_cell(sx, g.width);
  int iy = clamp_cell(sy, g.height);
  const int end_ix = clamp_cell(ex, g.width);
  const int end_iy = clamp_cell(ey, g.height);
  const int step_x = dx > 0.0 ? 1 : (dx < 0.0 ? -1 : 0);
  const int step_y = dy > 0.0 ? 1 : (dy < 0.0 ? -1 : 0);
  constexpr double kInf = 1e300;
  // Parameter (in units of the whole segment) at which the ray crosses the next x / y border.
  double t_max_x = kInf;
  double t_max_y = kInf;
  double t_delta_x = kInf;
  double t_delta_y = kInf;
  const double t_start = t0;
  if (step_x != 0) {
    const double next = step_x > 0 ? ix + 1.0 : static_cast<double>(ix);
    t_max_x = t_start + (next - sx) / dx;
    t_delta_x = 1.0 / std::abs(dx);
  }
  if (step_y != 0) {
    const double next = step_y > 0 ? iy + 1.0 : static_cast<double>(iy);
    t_max_y = t_start + (next - sy) / dy;
    t_delta_y = 1.0 / std::abs(dy);
  }
  const int max_steps = std::abs(end_ix - ix) + std::abs(end_iy - iy) + 1;
  for (int n = 0; n <= max_steps; ++n) {
    const std::size_t i = static_cast<std::size_t>(iy) * static_cast<std::size_t>(g.width) +
                          static_cast<std::size_t>(ix);
    if (s.hit_epoch[i] == epoch) return;  // the seed: the free ray stops at an occupied cell
    if (s.free_epoch[i] != epoch) {
      s.free_epoch[i] = epoch;
      out.set(i, free_bba);
      ++s.stats.free_cells;
    }
    if (ix == end_ix && iy == end_iy) return;
    if (t_max_x < t_max_y) {
      ix += step_x;
      t_max_x += t_delta_x;
    } else {
      iy += step_y;
      t_max_y += t_delta_y;
    }
    if (ix < 0 || iy < 0 || ix >= g.width || iy >= g.height) return;
  }
}

}  // namespace

void build_laser_grid(const LaserScan& scan, const Pose3& T_vehicle_sensor, const LaserModelParams& params,
                      EvidenceGrid& out, LaserGridScratch& scratch) {
  const GridGeometry& g = out.geometry();
  const std::size_t n_cells = g.cells();
  out.reset_vacuous();
  scratch.stats = LaserGridStats{};
  scratch.stats.points_in = scan.points.size();
  if (scratch.hit_epoch.size() != n_cells) {
    scratch.hit_epoch.assign(n_cells, 0);
    scratch.free_epoch.assign(n_cells, 0);
    scratch.epoch = 0;
  }
  if (++scratch.epoch == 0) {  // wrapped: forget every old mark
    std::fill(scratch.hit_epoch.begin(), scratch.hit_epoch.end(), 0U);
    std::fill(scratch.free_epoch.begin(), scratch.free_epoch.end(), 0U);
    scratch.epoch = 1;
  }
  const std::uint32_t epoch = scratch.epoch;
  scratch.rays.clear();
  // At most one ray per point. Reserving the container's capacity (the slot pool's bound on points
  // per scan), not this scan's size, means a later, longer scan does not reallocate.
  if (scratch.rays.capacity() < scan.points.capacity()) scratch.rays.reserve(scan.points.capacity());

  const float lambda = std::clamp(params.lambda, 0.0F, 1.0F);
  const Bba occ_bba{0.0F, 0.0F, lambda, 1.0F - lambda};
  const Bba free_bba{0.0F, lambda, 0.0F, 1.0F - lambda};
  const Eigen::Vector3d origin = T_vehicle_sensor.translation();

  // Pass 1: select the echoes, mark every impact occupied (Eq. 1, A = O).
  for (const LaserPoint& pt : scan.points) {
    int layer = pt.layer;
    if (layer < 0) layer = layer_from_elevation(pt.x_m, pt.y_m, pt.z_m);
    if (layer < 0 || layer >= kLdmrsLayerCount || (params.layer_mask & (1U << layer)) == 0) {
      ++scratch.stats.rejected_layer;
      continue;
    }
    const bool ground_flag = params.reject_ground && (pt.flags & kPointGround) != 0;
    if (!ground_flag && rejected_by_flags(pt.flags, params)) {
      ++scratch.stats.rejected_flags;
      continue;
    }
    const Eigen::Vector3d ps(pt.x_m, pt.y_m, pt.z_m);
    const double range = ps.norm();
    if (!std::isfinite(range) || range < params.min_range_m) {
      ++scratch.stats.rejected_min_range;
      continue;
    }
    const Eigen::Vector3d pv = T_vehicle_sensor * ps;
    const bool too_low =
        params.reject_below_height_m > 0.0 && params.ground_z_m - pv.z() < params.reject_below_height_m;
    if (ground_flag || too_low) {
      ++(ground_flag ? scratch.stats.rejected_flags : scratch.stats.rejected_height);
      if (params.ground_echoes_clear && range <= params.max_range_m) {
        // The beam reached the road: the cells before it are free, the echo itself is no obstacle.
        scratch.rays.push_back(LaserGridScratch::Ray{origin.x(), origin.y(), pv.x(), pv.y(), false});
        ++scratch.stats.ground_clearing;
      }
      continue;
    }
    LaserGridScratch::Ray ray{origin.x(), origin.y(), pv.x(), pv.y(), true};
    if (range > params.max_range_m) {
      ++scratch.stats.beyond_max_range;
      if (!params.clear_to_max_range) continue;
      const double k = params.max_range_m / range;
      ray.x1_m = origin.x() + (pv.x() - origin.x()) * k;
      ray.y1_m = origin.y() + (pv.y() - origin.y()) * k;
      ray.hit = false;
    } else if (const auto c = g.cell_of(pv.x(), pv.y())) {
      const std::size_t i = g.index(*c);
      if (scratch.hit_epoch[i] != epoch) {
        scratch.hit_epoch[i] = epoch;
        out.set(i, occ_bba);
        ++scratch.stats.occupied_cells;
      }
      ++scratch.stats.used;
    } else {
      ++scratch.stats.outside_grid;
      ++scratch.stats.used;
    }
    scratch.rays.push_back(ray);
  }

  // Pass 2: free rays (Eq. 1, A = F), each stopping at the first cell occupied in this scan.
  for (const LaserGridScratch::Ray& ray : scratch.rays) cast_free(ray, g, epoch, scratch, out, free_bba);
}

}  // namespace evigrid
