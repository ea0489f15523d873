// Evidence grids: a geometry plus the four mass planes stored as a structure of arrays, so that a
// fusion kernel streams contiguous memory. Local grids are in the vehicle frame (x forward,
// y right); tiles of the global map are in the world frame (x north, y east).
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "evigrid/bba.hpp"

namespace evigrid {

enum class Frame : std::uint8_t { kVehicle, kWorld };

struct CellIndex {
  int ix = 0;  // column, along x
  int iy = 0;  // row, along y
  friend bool operator==(const CellIndex&, const CellIndex&) = default;
};

/// Where a grid lies: cell (ix, iy) covers [origin_x + ix·res, origin_x + (ix+1)·res) ×
/// [origin_y + iy·res, origin_y + (iy+1)·res). Storage is row-major: index = iy·width + ix.
struct GridGeometry {
  double resolution_m = 0.4;
  double origin_x_m = 0.0;  // corner of cell (0, 0), lowest x
  double origin_y_m = 0.0;  // corner of cell (0, 0), lowest y
  int width = 0;            // cells along x
  int height = 0;           // cells along y
  Frame frame = Frame::kVehicle;

  [[nodiscard]] std::size_t cells() const {
    return static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  }
  [[nodiscard]] std::size_t index(CellIndex c) const {
    return static_cast<std::size_t>(c.iy) * static_cast<std::size_t>(width) +
           static_cast<std::size_t>(c.ix);
  }
  [[nodiscard]] bool contains(CellIndex c) const {
    return c.ix >= 0 && c.iy >= 0 && c.ix < width && c.iy < height;
  }
  /// The cell holding (x, y), exact at borders: a point on a border belongs to the cell above it.
  /// std::nullopt outside the grid (or for a non-finite coordinate).
  [[nodiscard]] std::optional<CellIndex> cell_of(double x_m, double y_m) const;
  /// The unbounded cell coordinate along one axis, exact at borders (floor semantics).
  [[nodiscard]] static std::int64_t axis_cell(double v_m, double origin_m, double res_m);
  /// Centre of a cell in the grid's frame [m].
  [[nodiscard]] double centre_x(int ix) const { return origin_x_m + (ix + 0.5) * resolution_m; }
  [[nodiscard]] double centre_y(int iy) const { return origin_y_m + (iy + 0.5) * resolution_m; }
  friend bool operator==(const GridGeometry&, const GridGeometry&) = default;
};

// Inline: the ray caster and the temporal merge call cell_of once per cell visited.
inline std::int64_t GridGeometry::axis_cell(double v_m, double origin_m, double res_m) {
  // floor((v - o) / r) can land one cell off when v sits exactly on a border, because the
  // division rounds. Correct it against the border positions computed the same way as
  // centre/border coordinates are (o + k·r), so a point on a border always maps to cell k.
  const double rel = v_m - origin_m;
  auto k = static_cast<std::int64_t>(std::floor(rel / res_m));
  if (origin_m + static_cast<double>(k + 1) * res_m <= v_m) {
    ++k;
  } else if (origin_m + static_cast<double>(k) * res_m > v_m) {
    --k;
  }
  return k;
}

inline std::optional<CellIndex> GridGeometry::cell_of(double x_m, double y_m) const {
  if (!std::isfinite(x_m) || !std::isfinite(y_m)) return std::nullopt;
  const std::int64_t ix = axis_cell(x_m, origin_x_m, resolution_m);
  const std::int64_t iy = axis_cell(y_m, origin_y_m, resolution_m);
  if (ix < 0 || iy < 0 || ix >= width || iy >= height) return std::nullopt;
  return CellIndex{static_cast<int>(ix), static_cast<int>(iy)};
}

/// 64-byte aligned float storage so that SIMD loads of a plane start on a cache line.
struct AlignedFree {
  void operator()(float* p) const noexcept;
};
using AlignedFloats = std::unique_ptr<float[], AlignedFree>;
AlignedFloats make_aligned_floats(std::size_t n);

/// Mass planes over a geometry. Starts vacuous (m(Ω) = 1 everywhere).
class EvidenceGrid {
 public:
  EvidenceGrid() = default;
  explicit EvidenceGrid(const GridGeometry& geometry);
  EvidenceGrid(const EvidenceGrid& other);
  EvidenceGrid& operator=(const EvidenceGrid& other);
  EvidenceGrid(EvidenceGrid&&) noexcept = default;
  EvidenceGrid& operator=(EvidenceGrid&&) noexcept = default;
  ~EvidenceGrid() = default;

  [[nodiscard]] const GridGeometry& geometry() const { return geometry_; }
  [[nodiscard]] std::size_t cells() const { return geometry_.cells(); }

  /// Every cell back to the vacuous BBA, without reallocating.
  void reset_vacuous();

  [[nodiscard]] std::span<float> empty() { return {empty_.get(), cells()}; }
  [[nodiscard]] std::span<float> free() { return {free_.get(), cells()}; }
  [[nodiscard]] std::span<float> occ() { return {occ_.get(), cells()}; }
  [[nodiscard]] std::span<float> omega() { return {omega_.get(), cells()}; }
  [[nodiscard]] std::span<const float> empty() const { return {empty_.get(), cells()}; }
  [[nodiscard]] std::span<const float> free() const { return {free_.get(), cells()}; }
  [[nodiscard]] std::span<const float> occ() const { return {occ_.get(), cells()}; }
  [[nodiscard]] std::span<const float> omega() const { return {omega_.get(), cells()}; }

  [[nodiscard]] Bba at(std::size_t i) const { return Bba{empty_[i], free_[i], occ_[i], omega_[i]}; }
  [[nodiscard]] Bba at(CellIndex c) const { return at(geometry_.index(c)); }
  void set(std::size_t i, const Bba& m) {
    empty_[i] = m.empty;
    free_[i] = m.free;
    occ_[i] = m.occ;
    omega_[i] = m.omega;
  }
  void set(CellIndex c, const Bba& m) { set(geometry_.index(c), m); }

 private:
  GridGeometry geometry_;
  AlignedFloats empty_;
  AlignedFloats free_;
  AlignedFloats occ_;
  AlignedFloats omega_;
};

}  // namespace evigrid
