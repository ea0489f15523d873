// Scalar reference of the grid quality reduction: evigrid::entropy()/specificity() per cell
// (std::log), summed in double one cell at a time. Compiled with -fno-tree-vectorize.
#include "evigrid/bba.hpp"
#include "src/grid_kernels.hpp"

namespace evigrid::detail {

QualitySums quality_scalar(const QualityArgs& p) {
  QualitySums s;
  for (std::size_t i = 0; i < p.n; ++i) {
    const Bba m{p.empty[i], p.free[i], p.occ[i], p.omega[i]};
    const double e = entropy(m);
    const double sp = specificity(m);
    s.entropy += e;
    s.specificity += sp;
    if (m.omega < kObservedOmegaBelow) {
      s.observed_entropy += e;
      s.observed_specificity += sp;
      ++s.observed;
    }
  }
  return s;
}

}  // namespace evigrid::detail
