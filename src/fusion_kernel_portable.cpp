// Portable path of the grid fusion kernel: branch-free loops the compiler vectorises for the
// baseline ISA (SSE2 on x86-64, NEON on AArch64). Same operations, in the same order, as
// evigrid::dempster()/conjunctive(), so results are bit-identical to the scalar reference.
// `#pragma GCC ivdep`: out may be exactly a or b (same index read before written, no loop-carried
// dependence), which the compiler cannot prove, and 13 pointers are too many for its alias checks.
#include "src/grid_kernels.hpp"

#if defined(__clang__)
#define EVIGRID_VECTORIZE_LOOP _Pragma("clang loop vectorize(assume_safety)")
#elif defined(__GNUC__)
#define EVIGRID_VECTORIZE_LOOP _Pragma("GCC ivdep")
#else
#define EVIGRID_VECTORIZE_LOOP
#endif

namespace evigrid::detail {

namespace {

template <Rule kRule, bool kConflict>
void fuse_loop(const FusionArgs& p) {
  const std::size_t n = p.n;
  EVIGRID_VECTORIZE_LOOP
  for (std::size_t i = 0; i < n; ++i) {
    const float ae = p.a_empty[i], af = p.a_free[i], ao = p.a_occ[i], aw = p.a_omega[i];
    const float be = p.b_empty[i], bf = p.b_free[i], bo = p.b_occ[i], bw = p.b_omega[i];
    const float f = af * bf + (af * bw + aw * bf);
    const float o = ao * bo + (ao * bw + aw * bo);
    const float w = aw * bw;
    const float k_raw = (af * bo + ao * bf) + (ae + be - ae * be);
    const float k = k_raw > 1.0F ? 1.0F : k_raw;
    if constexpr (kRule == Rule::kConjunctive) {
      p.out_empty[i] = k;
      p.out_free[i] = f;
      p.out_occ[i] = o;
      p.out_omega[i] = w;
      if constexpr (kConflict) p.conflict[i] = k;
    } else {
      const float kept = f + o + w;
      const bool ok = kept >= kTotalConflictBelow;
      const float r = 1.0F / (ok ? kept : 1.0F);
      p.out_empty[i] = 0.0F;
      p.out_free[i] = ok ? f * r : 0.0F;
      p.out_occ[i] = ok ? o * r : 0.0F;
      p.out_omega[i] = ok ? w * r : 1.0F;
      if constexpr (kConflict) p.conflict[i] = ok ? k : 1.0F;
    }
  }
}

}  // namespace

void fuse_portable(const FusionArgs& p, Rule rule) {
  const bool with_conflict = p.conflict != nullptr;
  if (rule == Rule::kDempster) {
    with_conflict ? fuse_loop<Rule::kDempster, true>(p) : fuse_loop<Rule::kDempster, false>(p);
  } else {
    with_conflict ? fuse_loop<Rule::kConjunctive, true>(p) : fuse_loop<Rule::kConjunctive, false>(p);
  }
}

}  // namespace evigrid::detail
