// AVX-512F path of the grid fusion kernel, 16 cells per step, the tail with masked loads/stores.
// Compiled with -mavx512f (src/algebra.cmake) and only called when the CPU reports avx512f.
// Same operations, in the same order, as evigrid::dempster()/conjunctive() (no FMA; a true
// division), hence bit-identical to the scalar reference. See grid_kernels.hpp for why this unit
// uses nothing but intrinsics.
#include <immintrin.h>

#include "src/grid_kernels.hpp"

namespace evigrid::detail {

namespace {

constexpr std::size_t kWidth = 16;

template <bool kTail>
inline __m512 load(const float* p, __mmask16 m) {
  if constexpr (kTail) {
    return _mm512_maskz_loadu_ps(m, p);
  } else {
    return _mm512_loadu_ps(p);
  }
}

template <bool kTail, bool kStream>
inline void store(float* p, __m512 v, __mmask16 m) {
  if constexpr (kTail) {
    _mm512_mask_storeu_ps(p, m, v);
  } else if constexpr (kStream) {
    _mm512_stream_ps(p, v);
  } else {
    _mm512_storeu_ps(p, v);
  }
}

template <Rule kRule, bool kConflict, bool kStream, bool kTail>
inline void step(const FusionArgs& p, std::size_t i, __mmask16 m) {
  const __m512 ae = load<kTail>(p.a_empty + i, m), af = load<kTail>(p.a_free + i, m);
  const __m512 ao = load<kTail>(p.a_occ + i, m), aw = load<kTail>(p.a_omega + i, m);
  const __m512 be = load<kTail>(p.b_empty + i, m), bf = load<kTail>(p.b_free + i, m);
  const __m512 bo = load<kTail>(p.b_occ + i, m), bw = load<kTail>(p.b_omega + i, m);
  const __m512 one = _mm512_set1_ps(1.0F);
  const __m512 f = _mm512_add_ps(_mm512_mul_ps(af, bf), _mm512_add_ps(_mm512_mul_ps(af, bw), _mm512_mul_ps(aw, bf)));
  const __m512 o = _mm512_add_ps(_mm512_mul_ps(ao, bo), _mm512_add_ps(_mm512_mul_ps(ao, bw), _mm512_mul_ps(aw, bo)));
  const __m512 w = _mm512_mul_ps(aw, bw);
  const __m512 k_raw = _mm512_add_ps(_mm512_add_ps(_mm512_mul_ps(af, bo), _mm512_mul_ps(ao, bf)),
                                     _mm512_sub_ps(_mm512_add_ps(ae, be), _mm512_mul_ps(ae, be)));
  // (k > 1) ? 1 : k, as std::min(k, 1.0F) in bba.hpp.
  const __m512 k = _mm512_mask_blend_ps(_mm512_cmp_ps_mask(k_raw, one, _CMP_GT_OQ), k_raw, one);
  if constexpr (kRule == Rule::kConjunctive) {
    store<kTail, kStream>(p.out_empty + i, k, m);
    store<kTail, kStream>(p.out_free + i, f, m);
    store<kTail, kStream>(p.out_occ + i, o, m);
    store<kTail, kStream>(p.out_omega + i, w, m);
    if constexpr (kConflict) store<kTail, kStream>(p.conflict + i, k, m);
  } else {
    const __m512 kept = _mm512_add_ps(_mm512_add_ps(f, o), w);
    const __mmask16 ok = _mm512_cmp_ps_mask(kept, _mm512_set1_ps(kTotalConflictBelow), _CMP_GE_OQ);
    const __m512 r = _mm512_div_ps(one, _mm512_mask_blend_ps(ok, one, kept));
    const __m512 zero = _mm512_setzero_ps();
    store<kTail, kStream>(p.out_empty + i, zero, m);
    store<kTail, kStream>(p.out_free + i, _mm512_maskz_mul_ps(ok, f, r), m);
    store<kTail, kStream>(p.out_occ + i, _mm512_maskz_mul_ps(ok, o, r), m);
    store<kTail, kStream>(p.out_omega + i, _mm512_mask_mul_ps(one, ok, w, r), m);
    if constexpr (kConflict) store<kTail, kStream>(p.conflict + i, _mm512_mask_blend_ps(ok, one, k), m);
  }
}

template <Rule kRule, bool kConflict, bool kStream>
void fuse_loop(const FusionArgs& p) {
  std::size_t i = 0;
  for (; i + kWidth <= p.n; i += kWidth) step<kRule, kConflict, kStream, false>(p, i, 0);
  if (i < p.n) {
    const auto m = static_cast<__mmask16>((1U << (p.n - i)) - 1U);
    step<kRule, kConflict, kStream, true>(p, i, m);
  }
  if constexpr (kStream) _mm_sfence();
}

template <Rule kRule>
void fuse_rule(const FusionArgs& p) {
  const bool c = p.conflict != nullptr;
  if (p.stream) {
    c ? fuse_loop<kRule, true, true>(p) : fuse_loop<kRule, false, true>(p);
  } else {
    c ? fuse_loop<kRule, true, false>(p) : fuse_loop<kRule, false, false>(p);
  }
}

}  // namespace

void fuse_avx512(const FusionArgs& p, Rule rule) {
  if (rule == Rule::kDempster) {
    fuse_rule<Rule::kDempster>(p);
  } else {
    fuse_rule<Rule::kConjunctive>(p);
  }
}

}  // namespace evigrid::detail
