// Grid quality (Yager): mean entropy and specificity of a grid, over all cells and over observed
// cells — the measures of the seed's Figures 7–8 (DESIGN.md "Quality metrics"). Per cell the
// definitions are evigrid::entropy() and evigrid::specificity() of bba.hpp. A vectorised reduction
// with the same run-time path selection as the fusion kernel; sums are accumulated in double so the
// means over 16 M cells stay accurate; every path agrees with the scalar reference within 1e-6.
#pragma once

#include <cstddef>

#include "evigrid/grid.hpp"
#include "evigrid/mass_planes.hpp"
#include "evigrid/simd_path.hpp"

namespace evigrid {

/// A cell is observed when some evidence reached it: m(Ω) < 1 − kObservedMargin.
inline constexpr float kObservedMargin = 1e-6F;
[[nodiscard]] inline bool is_observed(float omega) { return omega < 1.0F - kObservedMargin; }

struct GridQuality {
  std::size_t cells = 0;
  std::size_t observed_cells = 0;
  double mean_entropy = 0.0;               // over all cells (0 for an empty grid)
  double mean_specificity = 0.0;           // over all cells
  double observed_mean_entropy = 0.0;      // over observed cells (0 when none is observed)
  double observed_mean_specificity = 0.0;  // over observed cells
};

/// Throws std::invalid_argument on planes of different lengths or an unavailable path.
[[nodiscard]] GridQuality grid_quality(ConstMassPlanes m, SimdPath path = best_path());
[[nodiscard]] GridQuality grid_quality(const EvidenceGrid& grid, SimdPath path = best_path());

}  // namespace evigrid
