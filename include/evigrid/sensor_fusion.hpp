// Local sensor fusion (the seed's §II-C): the stereo grid SG is discounted by α_c, which falls
// with the distance to the camera (Eq. 8), then combined with the laser grid by Dempster's rule,
// FG = LG ⊕ SG' (Eqs. 9–11). Both grids share the local grid geometry (local_grid.hpp).
#pragma once

#include <span>

#include "evigrid/grid.hpp"

namespace evigrid {

/// The discount law, α_c = clamp(full_confidence_range_m / d, min_alpha, max_alpha), d the
/// ground-plane distance from the stereo sensor to the cell centre (d ≤ 0 counts as 0, α = max).
/// So α_c = max_alpha up to full_confidence_range_m and then ∝ 1/d (the paper: "inversely
/// proportional to the euclidean distance"), never outside [min_alpha, max_alpha] ⊆ [0, 1].
struct FusionParams {
  double full_confidence_range_m = 10.0;  // [m] distance at which α_c = 1 before clamping
  double min_alpha = 0.0;                 // lower clamp of α_c
  double max_alpha = 1.0;                 // upper clamp of α_c
  friend bool operator==(const FusionParams&, const FusionParams&) = default;
};

/// α_c for a distance [m] under the law above.
[[nodiscard]] float stereo_discount_alpha(double distance_m, const FusionParams& p);

/// Fills alpha[i] = α_c for every cell of `g` (row-major, as the grid planes), the stereo sensor
/// at (sensor_x_m, sensor_y_m) in the grid's frame. The table depends only on the geometry and
/// the extrinsics, so a pipeline computes it once. alpha.size() must equal g.cells().
void stereo_discount_table(const GridGeometry& g, double sensor_x_m, double sensor_y_m, const FusionParams& p,
                           std::span<float> alpha);

/// In place, per cell: m'(A) = α·m(A) for A ≠ Ω, m'(Ω) = 1 − Σ_{A≠Ω} m'(A) (Eq. 8).
void discount_stereo_by_distance(EvidenceGrid& sg, std::span<const float> alpha);

/// Convenience: out = SG' for a sensor at (sensor_x_m, sensor_y_m). alpha_scratch holds the table
/// when it has ≥ sg.cells() floats; otherwise α is computed cell by cell (same result). `out`
/// takes sg's geometry, reallocating only when it differs.
void discount_stereo_by_distance(const EvidenceGrid& sg, double sensor_x_m, double sensor_y_m, const FusionParams& p,
                                 EvidenceGrid& out, std::span<float> alpha_scratch);

/// FG = LG ⊕ SG' cell by cell with the vectorised Dempster kernel; conflict[i] receives the
/// conflict mass K of cell i (total conflict K = 1 gives the kernel's defined result). All grids
/// share one geometry; conflict.size() == lg.cells() (or empty to skip it).
void fuse_laser_stereo(const EvidenceGrid& lg, const EvidenceGrid& sg_discounted, EvidenceGrid& fg,
                       std::span<float> conflict);

/// The laser's free evidence vouches only for its scan planes. A laser ray that passes under an
/// open door or a raised barrier (or over a low obstacle) says "nothing in my planes", not "the
/// cell is free"; combined as m(F) it would cancel the stereo's evidence of the obstacle it cannot
/// see. Decided: where the map holds a belief h ∈ [0, 1] that the cell contains structure outside
/// the laser band (stereo_model.hpp, the hidden plane), free evidence is discounted by it,
///   m'(F) = (1 − h)·m(F),  m'(Ω) = m(Ω) + h·m(F),  m(∅) and m(O) unchanged.
/// h = 0 returns the input; h = 1 removes the free mass.
[[nodiscard]] Bba discount_free_by_hidden(const Bba& m, float hidden);

/// The hidden plane of a stereo frame (StereoProcessor::hidden()): per local cell the occupied mass
/// of an obstacle outside the laser band, 0 where the camera looked and saw none, and this value
/// where the camera does not look (outside its field of view or the U-disparity's range).
inline constexpr float kOutOfStereoView = -1.0F;

/// FG = LG' ⊕ SG' where LG' is LG with its free mass discounted by the hidden occupied mass of SG'
/// (`hidden_discounted`, α-discounted like SG'). Cells with hidden mass 0 are those of
/// fuse_laser_stereo() above (the vectorised kernel); the others are recombined one by one.
void fuse_laser_stereo(const EvidenceGrid& lg, const EvidenceGrid& sg_discounted,
                       std::span<const float> hidden_discounted, EvidenceGrid& fg, std::span<float> conflict);

}  // namespace evigrid
