// The evidential laser model (Moras et al., the seed's Eq. 1): a scan becomes the local laser grid
// LG in the vehicle frame by ray casting on the ground plane. Crossed cells get m(F) = λ, impacted
// cells m(O) = λ, every touched cell m(Ω) = 1 − λ; untouched cells stay vacuous.
//
// Rules (decided here, pinned by tests/core/test_laser_model.cpp):
// - Each echo is moved to the vehicle frame with T_vehicle_sensor and projected on the ground
//   plane (its z dropped); its ray starts at the sensor origin projected the same way.
// - All impacts of the scan are marked first; then every ray is traversed cell by cell (exact
//   grid traversal, Amanatides–Woo) and marks free every cell it crosses up to, not including,
//   the first cell marked occupied in this scan (the seed's "the free ray stops at a cell already
//   marked occupied"). So a cell both crossed and hit in one scan is occupied, and the result does
//   not depend on the order of the points.
// - An echo is used when its layer is in `layer_mask` (layer −1 = unknown: derived from the
//   elevation angle in the scanner frame with layer_from_elevation(), ldmrs_geometry.hpp; an
//   echo outside every layer's band is rejected), it is not flagged ground/clutter/dirt/transparent when
//   the matching reject option is on, its range (3-D, from the sensor) lies in
//   [min_range_m, max_range_m], and (when `reject_below_height_m` > 0) it lies at least that high
//   above the ground plane z = ground_z_m of the vehicle frame (z down).
// - An echo dropped as ground (kPointGround with reject_ground, or by the height filter) makes no
//   occupied cell; with `ground_echoes_clear` its ray still marks free the cells up to it.
// - An echo beyond max_range_m leaves no occupied cell; when `clear_to_max_range` is on, its ray
//   still marks free the cells up to max_range_m (the space before a far return is measured
//   empty); off, it is ignored entirely.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "evigrid/geometry.hpp"
#include "evigrid/grid.hpp"
#include "evigrid/messages.hpp"

namespace evigrid {

struct LaserModelParams {
  float lambda = 0.7F;                  // laser confidence λ (seed: 0.7), in (0, 1]
  std::uint8_t layer_mask = 0x0F;       // bit k set: layer k used (0 lowest … 3); 0x01..0x08 = one
                                        // layer as in the paper, 0x0F = all four
  double min_range_m = 0.5;             // [m] closer echoes are dropped (own body, dirt on the glass)
  double max_range_m = 50.0;            // [m] farther echoes make no occupied cell
  bool clear_to_max_range = true;       // an echo beyond max range still clears up to max range
  bool reject_ground = true;            // drop echoes flagged ground (kPointGround)
  bool reject_clutter = true;           // drop echoes flagged clutter (rain, fog) (kPointClutter)
  bool reject_dirt = true;              // drop echoes flagged dirt (kPointDirt)
  bool reject_transparent = false;      // drop echoes flagged transparent (kPointTransparent)
  double ground_z_m = 1.6;              // [m] ground plane height in the vehicle frame (z down)
  double reject_below_height_m = 0.0;   // [m] > 0: drop echoes lower than this above the ground
                                        // (ground hits of logs without flags); 0: off
  bool ground_echoes_clear = true;      // an echo dropped as ground (flag or height) still marks
                                        // free the cells up to it: the beam reached the road
  friend bool operator==(const LaserModelParams&, const LaserModelParams&) = default;
};

/// Counts for the last scan built (for metrics and fault counters; not errors).
struct LaserGridStats {
  std::size_t points_in = 0;
  std::size_t used = 0;              // echoes that made an occupied cell
  std::size_t rejected_layer = 0;
  std::size_t rejected_flags = 0;
  std::size_t rejected_height = 0;
  std::size_t ground_clearing = 0;   // ground echoes whose ray cleared free space
  std::size_t rejected_min_range = 0;
  std::size_t beyond_max_range = 0;  // no occupied cell (free ray up to max range if configured)
  std::size_t outside_grid = 0;      // impact outside the local grid (its ray still clears inside)
  std::size_t occupied_cells = 0;
  std::size_t free_cells = 0;
};

/// Per-cell work arrays reused from scan to scan: after the first scan of a given geometry and
/// point count nothing is allocated. Not shared between threads (one per laser stage).
struct LaserGridScratch {
  struct Ray {
    double x0_m, y0_m;  // ray start on the ground plane (vehicle frame)
    double x1_m, y1_m;  // ray end (the impact, or the max-range point)
    bool hit;           // the end is an impact (occupied)
  };
  std::vector<std::uint32_t> hit_epoch;   // per cell: epoch of the last scan that hit it
  std::vector<std::uint32_t> free_epoch;  // per cell: epoch of the last scan that crossed it
  std::uint32_t epoch = 0;
  std::vector<Ray> rays;
  LaserGridStats stats;  // of the last scan
};

/// Builds LG for one scan into `out` (whose geometry is the local grid; every cell is first reset
/// to vacuous). T_vehicle_sensor maps scanner-frame points into the vehicle frame. No allocation
/// once `scratch` is warm; no exceptions.
void build_laser_grid(const LaserScan& scan, const Pose3& T_vehicle_sensor, const LaserModelParams& params,
                      EvidenceGrid& out, LaserGridScratch& scratch);

}  // namespace evigrid
