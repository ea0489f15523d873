// Scalar reference of the grid fusion kernel: a plain loop over evigrid::dempster() /
// conjunctive(). Compiled with -fno-tree-vectorize (src/algebra.cmake) so it stays the
// one-cell-at-a-time baseline the tests and benchmarks compare the vector paths with.
#include "evigrid/bba.hpp"
#include "src/grid_kernels.hpp"

namespace evigrid::detail {

void fuse_scalar(const FusionArgs& p, Rule rule) {
  for (std::size_t i = 0; i < p.n; ++i) {
    const Bba a{p.a_empty[i], p.a_free[i], p.a_occ[i], p.a_omega[i]};
    const Bba b{p.b_empty[i], p.b_free[i], p.b_occ[i], p.b_omega[i]};
    const Combination c = rule == Rule::kDempster ? dempster(a, b) : conjunctive(a, b);
    p.out_empty[i] = c.m.empty;
    p.out_free[i] = c.m.free;
    p.out_occ[i] = c.m.occ;
    p.out_omega[i] = c.m.omega;
    if (p.conflict != nullptr) p.conflict[i] = c.conflict;
  }
}

}  // namespace evigrid::detail
