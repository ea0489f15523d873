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
  // Plane pointers in locals: a store through a float* could otherwise alias the argument struct.
  const std::size_t n = p.n;
  const float *a_empty = p.a_empty, *a_free = p.a_free, *a_occ = p.a_occ, *a_omega = p.a_omega;
  const float *b_empty = p.b_empty, *b_free = p.b_free, *b_occ = p.b_occ, *b_omega = p.b_omega;
  float *out_empty = p.out_empty, *out_free = p.out_free, *out_occ = p.out_occ, *out_omega = p.out_omega;
  float* conflict = p.conflict;
  EVIGRID_VECTORIZE_LOOP
  for (std::size_t i = 0; i < n; ++i) {
    const float ae = a_empty[i], af = a_free[i], ao = a_occ[i], aw = a_omega[i];
    const float be = b_empty[i], bf = b_free[i], bo = b_occ[i], bw = b_omega[i];
    const float f = af * bf + (af * bw + aw * bf);
    const float o = ao * bo + (ao * bw + aw * bo);
    const float w = aw * bw;
    const float k_raw = (af * bo + ao * bf) + (ae + be - ae * be);
    const float k = k_raw > 1.0F ? 1.0F : k_raw;
    if constexpr (kRule == Rule::kConjunctive) {
      out_empty[i] = k;
      out_free[i] = f;
      out_occ[i] = o;
      out_omega[i] = w;
      if constexpr (kConflict) conflict[i] = k;
    } else {
      const float kept = f + o + w;
      const bool ok = kept >= kTotalConflictBelow;
      const float r = 1.0F / (ok ? kept : 1.0F);
      out_empty[i] = 0.0F;
      out_free[i] = ok ? f * r : 0.0F;
      out_occ[i] = ok ? o * r : 0.0F;
      out_omega[i] = ok ? w * r : 1.0F;
      if constexpr (kConflict) conflict[i] = ok ? k : 1.0F;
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
