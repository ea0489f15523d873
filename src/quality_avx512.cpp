// AVX-512F path of the grid quality reduction: 16 cells per step, polynomial ln (as in
// quality_portable.cpp, with FMA), per-cell values widened to double before they are summed.
// Compiled with -mavx512f; only intrinsics (see grid_kernels.hpp).
// GCC 12 warns about its own _mm512_undefined_*() inside the unmasked intrinsics (PR 105593, fixed
// in GCC 12.3); the pragma covers only the intrinsic headers.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#endif
#include <immintrin.h>
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif

#include "src/grid_kernels.hpp"

namespace evigrid::detail {

namespace {

inline __m512 ln_unit(__m512 x) {
  const __m512i bits = _mm512_castps_si512(x);
  __m512 e = _mm512_cvtepi32_ps(_mm512_sub_epi32(_mm512_srli_epi32(bits, 23), _mm512_set1_epi32(127)));
  __m512 m = _mm512_castsi512_ps(
      _mm512_or_si512(_mm512_and_si512(bits, _mm512_set1_epi32(0x007FFFFF)), _mm512_set1_epi32(0x3F800000)));
  const __mmask16 big = _mm512_cmp_ps_mask(m, _mm512_set1_ps(1.41421356F), _CMP_GT_OQ);
  m = _mm512_mask_mul_ps(m, big, m, _mm512_set1_ps(0.5F));
  e = _mm512_mask_add_ps(e, big, e, _mm512_set1_ps(1.0F));
  const __m512 one = _mm512_set1_ps(1.0F);
  const __m512 s = _mm512_div_ps(_mm512_sub_ps(m, one), _mm512_add_ps(m, one));
  const __m512 s2 = _mm512_mul_ps(s, s);
  __m512 poly = _mm512_set1_ps(1.0F / 9.0F);
  poly = _mm512_fmadd_ps(poly, s2, _mm512_set1_ps(1.0F / 7.0F));
  poly = _mm512_fmadd_ps(poly, s2, _mm512_set1_ps(1.0F / 5.0F));
  poly = _mm512_fmadd_ps(poly, s2, _mm512_set1_ps(1.0F / 3.0F));
  poly = _mm512_fmadd_ps(poly, s2, one);
  return _mm512_fmadd_ps(e, _mm512_set1_ps(0.693147181F), _mm512_mul_ps(_mm512_add_ps(s, s), poly));
}

// −m·ln pl with 0·ln 0 = 0, pl clamped to [FLT_MIN, 1].
inline __m512 term(__m512 m, __m512 pl) {
  pl = _mm512_max_ps(_mm512_min_ps(pl, _mm512_set1_ps(1.0F)), _mm512_set1_ps(kTotalConflictBelow));
  const __mmask16 pos = _mm512_cmp_ps_mask(m, _mm512_setzero_ps(), _CMP_GT_OQ);
  return _mm512_maskz_mul_ps(pos, _mm512_sub_ps(_mm512_setzero_ps(), m), ln_unit(pl));
}

inline __m512d low_pd(__m512 v) { return _mm512_cvtps_pd(_mm512_castps512_ps256(v)); }
inline __m512d high_pd(__m512 v) {
  return _mm512_cvtps_pd(_mm256_castpd_ps(_mm512_extractf64x4_pd(_mm512_castps_pd(v), 1)));
}

struct Acc {
  __m512d e_lo = _mm512_setzero_pd(), e_hi = _mm512_setzero_pd();
  __m512d s_lo = _mm512_setzero_pd(), s_hi = _mm512_setzero_pd();
  __m512d oe_lo = _mm512_setzero_pd(), oe_hi = _mm512_setzero_pd();
  __m512d os_lo = _mm512_setzero_pd(), os_hi = _mm512_setzero_pd();
  std::size_t observed = 0;
};

inline void step(Acc& acc, const QualityArgs& p, std::size_t i, __mmask16 lanes) {
  const __m512 me = _mm512_maskz_loadu_ps(lanes, p.empty + i);
  const __m512 mf = _mm512_maskz_loadu_ps(lanes, p.free + i);
  const __m512 mo = _mm512_maskz_loadu_ps(lanes, p.occ + i);
  const __m512 mw = _mm512_maskz_loadu_ps(lanes, p.omega + i);
  const __m512 e = _mm512_add_ps(_mm512_add_ps(term(mf, _mm512_add_ps(mf, mw)), term(mo, _mm512_add_ps(mo, mw))),
                                 term(mw, _mm512_sub_ps(_mm512_set1_ps(1.0F), me)));
  const __m512 s = _mm512_add_ps(_mm512_add_ps(mf, mo), _mm512_mul_ps(_mm512_set1_ps(0.5F), mw));
  const __mmask16 obs =
      _mm512_mask_cmp_ps_mask(lanes, mw, _mm512_set1_ps(kObservedOmegaBelow), _CMP_LT_OQ);
  const auto obs_lo = static_cast<__mmask8>(obs & 0xFFU);
  const auto obs_hi = static_cast<__mmask8>(obs >> 8);
  const __m512d e_lo = low_pd(e), e_hi = high_pd(e), s_lo = low_pd(s), s_hi = high_pd(s);
  acc.e_lo = _mm512_add_pd(acc.e_lo, e_lo);
  acc.e_hi = _mm512_add_pd(acc.e_hi, e_hi);
  acc.s_lo = _mm512_add_pd(acc.s_lo, s_lo);
  acc.s_hi = _mm512_add_pd(acc.s_hi, s_hi);
  acc.oe_lo = _mm512_mask_add_pd(acc.oe_lo, obs_lo, acc.oe_lo, e_lo);
  acc.oe_hi = _mm512_mask_add_pd(acc.oe_hi, obs_hi, acc.oe_hi, e_hi);
  acc.os_lo = _mm512_mask_add_pd(acc.os_lo, obs_lo, acc.os_lo, s_lo);
  acc.os_hi = _mm512_mask_add_pd(acc.os_hi, obs_hi, acc.os_hi, s_hi);
  acc.observed += static_cast<std::size_t>(__builtin_popcount(obs));
}

}  // namespace

QualitySums quality_avx512(const QualityArgs& p) {
  Acc acc;
  std::size_t i = 0;
  for (; i + 16 <= p.n; i += 16) step(acc, p, i, static_cast<__mmask16>(0xFFFFU));
  if (i < p.n) step(acc, p, i, static_cast<__mmask16>((1U << (p.n - i)) - 1U));
  return QualitySums{_mm512_reduce_add_pd(_mm512_add_pd(acc.e_lo, acc.e_hi)),
                     _mm512_reduce_add_pd(_mm512_add_pd(acc.s_lo, acc.s_hi)),
                     _mm512_reduce_add_pd(_mm512_add_pd(acc.oe_lo, acc.oe_hi)),
                     _mm512_reduce_add_pd(_mm512_add_pd(acc.os_lo, acc.os_hi)), acc.observed};
}

}  // namespace evigrid::detail
