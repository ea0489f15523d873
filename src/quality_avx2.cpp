// AVX2 + FMA path of the grid quality reduction: 8 cells per step, polynomial ln (as in
// quality_portable.cpp), per-cell values widened to double before they are summed; the tail with
// masked loads. Compiled with -mavx2 -mfma; only intrinsics (see grid_kernels.hpp).
#include <immintrin.h>

#include "src/grid_kernels.hpp"

namespace evigrid::detail {

namespace {

inline __m256 ln_unit(__m256 x) {
  const __m256i bits = _mm256_castps_si256(x);
  __m256 e = _mm256_cvtepi32_ps(_mm256_sub_epi32(_mm256_srli_epi32(bits, 23), _mm256_set1_epi32(127)));
  __m256 m = _mm256_castsi256_ps(
      _mm256_or_si256(_mm256_and_si256(bits, _mm256_set1_epi32(0x007FFFFF)), _mm256_set1_epi32(0x3F800000)));
  const __m256 big = _mm256_cmp_ps(m, _mm256_set1_ps(1.41421356F), _CMP_GT_OQ);
  m = _mm256_blendv_ps(m, _mm256_mul_ps(m, _mm256_set1_ps(0.5F)), big);
  e = _mm256_add_ps(e, _mm256_and_ps(big, _mm256_set1_ps(1.0F)));
  const __m256 one = _mm256_set1_ps(1.0F);
  const __m256 s = _mm256_div_ps(_mm256_sub_ps(m, one), _mm256_add_ps(m, one));
  const __m256 s2 = _mm256_mul_ps(s, s);
  __m256 poly = _mm256_set1_ps(1.0F / 9.0F);
  poly = _mm256_fmadd_ps(poly, s2, _mm256_set1_ps(1.0F / 7.0F));
  poly = _mm256_fmadd_ps(poly, s2, _mm256_set1_ps(1.0F / 5.0F));
  poly = _mm256_fmadd_ps(poly, s2, _mm256_set1_ps(1.0F / 3.0F));
  poly = _mm256_fmadd_ps(poly, s2, one);
  return _mm256_fmadd_ps(e, _mm256_set1_ps(0.693147181F), _mm256_mul_ps(_mm256_add_ps(s, s), poly));
}

// −m·ln pl with 0·ln 0 = 0, pl clamped to [FLT_MIN, 1].
inline __m256 term(__m256 m, __m256 pl) {
  pl = _mm256_max_ps(_mm256_min_ps(pl, _mm256_set1_ps(1.0F)), _mm256_set1_ps(kTotalConflictBelow));
  const __m256 pos = _mm256_cmp_ps(m, _mm256_setzero_ps(), _CMP_GT_OQ);
  return _mm256_and_ps(pos, _mm256_mul_ps(_mm256_sub_ps(_mm256_setzero_ps(), m), ln_unit(pl)));
}

inline __m256d low_pd(__m256 v) { return _mm256_cvtps_pd(_mm256_castps256_ps128(v)); }
inline __m256d high_pd(__m256 v) { return _mm256_cvtps_pd(_mm256_extractf128_ps(v, 1)); }

inline double hsum(__m256d v) {
  const __m128d s = _mm_add_pd(_mm256_castpd256_pd128(v), _mm256_extractf128_pd(v, 1));
  return _mm_cvtsd_f64(_mm_add_sd(s, _mm_unpackhi_pd(s, s)));
}

struct Acc {
  __m256d e_lo = _mm256_setzero_pd(), e_hi = _mm256_setzero_pd();
  __m256d s_lo = _mm256_setzero_pd(), s_hi = _mm256_setzero_pd();
  __m256d oe_lo = _mm256_setzero_pd(), oe_hi = _mm256_setzero_pd();
  __m256d os_lo = _mm256_setzero_pd(), os_hi = _mm256_setzero_pd();
  std::size_t observed = 0;
};

template <bool kTail>
inline __m256 load(const float* p, __m256i m) {
  if constexpr (kTail) {
    return _mm256_maskload_ps(p, m);
  } else {
    return _mm256_loadu_ps(p);
  }
}

template <bool kTail>
inline void step(Acc& acc, const QualityArgs& p, std::size_t i, __m256i lanes) {
  const __m256 me = load<kTail>(p.empty + i, lanes), mf = load<kTail>(p.free + i, lanes);
  const __m256 mo = load<kTail>(p.occ + i, lanes), mw = load<kTail>(p.omega + i, lanes);
  const __m256 e = _mm256_add_ps(_mm256_add_ps(term(mf, _mm256_add_ps(mf, mw)), term(mo, _mm256_add_ps(mo, mw))),
                                 term(mw, _mm256_sub_ps(_mm256_set1_ps(1.0F), me)));
  const __m256 s = _mm256_add_ps(_mm256_add_ps(mf, mo), _mm256_mul_ps(_mm256_set1_ps(0.5F), mw));
  __m256 obs = _mm256_cmp_ps(mw, _mm256_set1_ps(kObservedOmegaBelow), _CMP_LT_OQ);
  if constexpr (kTail) obs = _mm256_and_ps(obs, _mm256_castsi256_ps(lanes));
  const __m256 oe = _mm256_and_ps(obs, e), os = _mm256_and_ps(obs, s);
  acc.e_lo = _mm256_add_pd(acc.e_lo, low_pd(e));
  acc.e_hi = _mm256_add_pd(acc.e_hi, high_pd(e));
  acc.s_lo = _mm256_add_pd(acc.s_lo, low_pd(s));
  acc.s_hi = _mm256_add_pd(acc.s_hi, high_pd(s));
  acc.oe_lo = _mm256_add_pd(acc.oe_lo, low_pd(oe));
  acc.oe_hi = _mm256_add_pd(acc.oe_hi, high_pd(oe));
  acc.os_lo = _mm256_add_pd(acc.os_lo, low_pd(os));
  acc.os_hi = _mm256_add_pd(acc.os_hi, high_pd(os));
  acc.observed += static_cast<std::size_t>(__builtin_popcount(static_cast<unsigned>(_mm256_movemask_ps(obs))));
}

}  // namespace

QualitySums quality_avx2(const QualityArgs& p) {
  Acc acc;
  std::size_t i = 0;
  for (; i + 8 <= p.n; i += 8) step<false>(acc, p, i, _mm256_setzero_si256());
  if (i < p.n) {
    const __m256i m = _mm256_cmpgt_epi32(_mm256_set1_epi32(static_cast<int>(p.n - i)),
                                         _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7));
    step<true>(acc, p, i, m);
  }
  return QualitySums{hsum(_mm256_add_pd(acc.e_lo, acc.e_hi)), hsum(_mm256_add_pd(acc.s_lo, acc.s_hi)),
                     hsum(_mm256_add_pd(acc.oe_lo, acc.oe_hi)), hsum(_mm256_add_pd(acc.os_lo, acc.os_hi)),
                     acc.observed};
}

}  // namespace evigrid::detail
