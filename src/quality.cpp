// Public entry point of the grid quality reduction: argument checks, dispatch, means from sums.
#include "evigrid/quality.hpp"

#include <stdexcept>
#include <string>

#include "src/grid_kernels.hpp"

namespace evigrid {

static_assert(detail::kObservedOmegaBelow == 1.0F - kObservedMargin, "kernels and is_observed() must agree");

GridQuality grid_quality(ConstMassPlanes m, SimdPath path) {
  if (!m.consistent()) throw std::invalid_argument("grid quality: the four mass planes must have the same length");
  if (!is_available(path)) {
    throw std::invalid_argument("grid quality: path '" + std::string(to_string(path)) +
                                "' is not supported by this CPU");
  }
  const detail::QualityArgs args{m.empty.data(), m.free.data(), m.occ.data(), m.omega.data(), m.empty.size()};
  GridQuality q;
  q.cells = args.n;
  if (args.n == 0) return q;
  detail::QualitySums s;
  switch (path) {
    case SimdPath::kScalar: s = detail::quality_scalar(args); break;
    case SimdPath::kPortable: s = detail::quality_portable(args); break;
#if defined(__x86_64__)
    case SimdPath::kAvx2: s = detail::quality_avx2(args); break;
    case SimdPath::kAvx512: s = detail::quality_avx512(args); break;
#else
    case SimdPath::kAvx2:
    case SimdPath::kAvx512: throw std::invalid_argument("grid quality: unknown path");
#endif
  }
  const auto n = static_cast<double>(args.n);
  q.observed_cells = s.observed;
  q.mean_entropy = s.entropy / n;
  q.mean_specificity = s.specificity / n;
  if (s.observed > 0) {
    const auto no = static_cast<double>(s.observed);
    q.observed_mean_entropy = s.observed_entropy / no;
    q.observed_mean_specificity = s.observed_specificity / no;
  }
  return q;
}

GridQuality grid_quality(const EvidenceGrid& grid, SimdPath path) { return grid_quality(planes(grid), path); }

}  // namespace evigrid
