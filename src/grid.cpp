// EvidenceGrid storage and the world↔cell conversion.
#include "evigrid/grid.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <new>

namespace evigrid {

void AlignedFree::operator()(float* p) const noexcept { std::free(p); }

AlignedFloats make_aligned_floats(std::size_t n) {
  constexpr std::size_t kAlign = 64;
  const std::size_t bytes = std::max<std::size_t>(kAlign, (n * sizeof(float) + kAlign - 1) / kAlign * kAlign);
  void* p = std::aligned_alloc(kAlign, bytes);
  if (p == nullptr) throw std::bad_alloc();
  return AlignedFloats(static_cast<float*>(p));
}

EvidenceGrid::EvidenceGrid(const GridGeometry& geometry)
    : geometry_(geometry),
      empty_(make_aligned_floats(geometry.cells())),
      free_(make_aligned_floats(geometry.cells())),
      occ_(make_aligned_floats(geometry.cells())),
      omega_(make_aligned_floats(geometry.cells())) {
  reset_vacuous();
}

EvidenceGrid::EvidenceGrid(const EvidenceGrid& other) : EvidenceGrid(other.geometry_) {
  *this = other;
}

EvidenceGrid& EvidenceGrid::operator=(const EvidenceGrid& other) {
  if (this == &other) return *this;
  if (!(geometry_ == other.geometry_) || !empty_) {
    if (geometry_.cells() != other.geometry_.cells() || !empty_) {
      empty_ = make_aligned_floats(other.cells());
      free_ = make_aligned_floats(other.cells());
      occ_ = make_aligned_floats(other.cells());
      omega_ = make_aligned_floats(other.cells());
    }
    geometry_ = other.geometry_;
  }
  const std::size_t bytes = cells() * sizeof(float);
  if (bytes > 0) {
    std::memcpy(empty_.get(), other.empty_.get(), bytes);
    std::memcpy(free_.get(), other.free_.get(), bytes);
    std::memcpy(occ_.get(), other.occ_.get(), bytes);
    std::memcpy(omega_.get(), other.omega_.get(), bytes);
  }
  return *this;
}

void EvidenceGrid::reset_vacuous() {
  const std::size_t n = cells();
  std::fill_n(empty_.get(), n, 0.0F);
  std::fill_n(free_.get(), n, 0.0F);
  std::fill_n(occ_.get(), n, 0.0F);
  std::fill_n(omega_.get(), n, 1.0F);
}

}  // namespace evigrid
