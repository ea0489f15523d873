// Views of the four mass planes m(∅), m(F), m(O), m(Ω) of a grid as spans: what the grid kernels
// (fusion_kernel.hpp, quality.hpp) take, so they work on an EvidenceGrid, a global-map tile or any
// caller-owned buffers alike.
#pragma once

#include <cstddef>
#include <span>

#include "evigrid/grid.hpp"

namespace evigrid {

struct ConstMassPlanes {
  std::span<const float> empty;
  std::span<const float> free;
  std::span<const float> occ;
  std::span<const float> omega;

  /// Number of cells, or 0 if the four planes differ in length (callers reject that).
  [[nodiscard]] std::size_t cells() const {
    const std::size_t n = empty.size();
    return (free.size() == n && occ.size() == n && omega.size() == n) ? n : 0;
  }
  [[nodiscard]] bool consistent() const {
    const std::size_t n = empty.size();
    return free.size() == n && occ.size() == n && omega.size() == n;
  }
};

struct MassPlanes {
  std::span<float> empty;
  std::span<float> free;
  std::span<float> occ;
  std::span<float> omega;

  [[nodiscard]] bool consistent() const {
    const std::size_t n = empty.size();
    return free.size() == n && occ.size() == n && omega.size() == n;
  }
  // NOLINTNEXTLINE(google-explicit-constructor): a mutable view is usable wherever a const one is.
  operator ConstMassPlanes() const { return {empty, free, occ, omega}; }
};

[[nodiscard]] inline ConstMassPlanes planes(const EvidenceGrid& g) {
  return {g.empty(), g.free(), g.occ(), g.omega()};
}
[[nodiscard]] inline MassPlanes planes(EvidenceGrid& g) { return {g.empty(), g.free(), g.occ(), g.omega()}; }

}  // namespace evigrid
