// Thin wrappers over the AVX2 and AVX-512F intrinsics that the vector kernels need (fusion_kernel_simd.hpp,
// quality_simd.hpp), so each kernel is written once as a template and instantiated per instruction
// set. Only the set the including unit is compiled for is defined (__AVX2__ / __AVX512F__). Everything
// here has internal linkage, so units compiled with different -m flags never share an out-of-line copy.
#pragma once

#include <cstddef>

// GCC 12 warns about its own _mm512_undefined_*() inside the unmasked intrinsics (PR 105593, fixed
// in GCC 12.3); the pragma covers only the intrinsic headers.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <immintrin.h>
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif

namespace evigrid::detail {
namespace {

#if defined(__AVX512F__)
struct Avx512Ops {
  using V = __m512;
  using M = __mmask16;
  static constexpr std::size_t kWidth = 16;

  static V load(const float* p) { return _mm512_loadu_ps(p); }
  static V load(const float* p, M m) { return _mm512_maskz_loadu_ps(m, p); }
  static void store(float* p, V v) { _mm512_storeu_ps(p, v); }
  static void store(float* p, V v, M m) { _mm512_mask_storeu_ps(p, m, v); }
  static void stream(float* p, V v) { _mm512_stream_ps(p, v); }
  static M all() { return static_cast<M>(0xFFFFU); }
  static M first(std::size_t lanes) { return static_cast<M>((1U << lanes) - 1U); }
  static unsigned count(M m) { return static_cast<unsigned>(__builtin_popcount(m)); }

  static V set1(float x) { return _mm512_set1_ps(x); }
  static V zero() { return _mm512_setzero_ps(); }
  static V add(V a, V b) { return _mm512_add_ps(a, b); }
  static V sub(V a, V b) { return _mm512_sub_ps(a, b); }
  static V mul(V a, V b) { return _mm512_mul_ps(a, b); }
  static V div(V a, V b) { return _mm512_div_ps(a, b); }
  static V fmadd(V a, V b, V c) { return _mm512_fmadd_ps(a, b, c); }
  static V min(V a, V b) { return _mm512_min_ps(a, b); }
  static V max(V a, V b) { return _mm512_max_ps(a, b); }
  static M gt(V a, V b) { return _mm512_cmp_ps_mask(a, b, _CMP_GT_OQ); }
  static M ge(V a, V b) { return _mm512_cmp_ps_mask(a, b, _CMP_GE_OQ); }
  static M lt(V a, V b) { return _mm512_cmp_ps_mask(a, b, _CMP_LT_OQ); }
  static M both(M a, M b) { return static_cast<M>(a & b); }
  /// m ? t : f per lane.
  static V select(M m, V t, V f) { return _mm512_mask_blend_ps(m, f, t); }

  /// x = 2^e·m, m in [1, 2), for positive normal x: returns e (as float) and m.
  static V exponent(V x) {
    const __m512i bits = _mm512_castps_si512(x);
    return _mm512_cvtepi32_ps(_mm512_sub_epi32(_mm512_srli_epi32(bits, 23), _mm512_set1_epi32(127)));
  }
  static V mantissa(V x) {
    const __m512i bits = _mm512_castps_si512(x);
    return _mm512_castsi512_ps(
        _mm512_or_si512(_mm512_and_si512(bits, _mm512_set1_epi32(0x007FFFFF)), _mm512_set1_epi32(0x3F800000)));
  }

  /// A double accumulator over the 16 float lanes (two halves of 8 doubles).
  struct Sum {
    __m512d lo = _mm512_setzero_pd();
    __m512d hi = _mm512_setzero_pd();
  };
  /// sum += v in the lanes of m (each lane widened to double first).
  static void accumulate(Sum& s, V v, M m) {
    const __m512d lo = _mm512_cvtps_pd(_mm512_castps512_ps256(v));
    const __m512d hi = _mm512_cvtps_pd(_mm256_castpd_ps(_mm512_extractf64x4_pd(_mm512_castps_pd(v), 1)));
    s.lo = _mm512_mask_add_pd(s.lo, static_cast<__mmask8>(m & 0xFFU), s.lo, lo);
    s.hi = _mm512_mask_add_pd(s.hi, static_cast<__mmask8>(m >> 8), s.hi, hi);
  }
  static double total(const Sum& s) { return _mm512_reduce_add_pd(_mm512_add_pd(s.lo, s.hi)); }
};
#endif

#if defined(__AVX2__) && defined(__FMA__)
struct Avx2Ops {
  using V = __m256;
  using M = __m256;  // all-ones lanes
  static constexpr std::size_t kWidth = 8;

  static V load(const float* p) { return _mm256_loadu_ps(p); }
  static V load(const float* p, M m) { return _mm256_maskload_ps(p, _mm256_castps_si256(m)); }
  static void store(float* p, V v) { _mm256_storeu_ps(p, v); }
  static void store(float* p, V v, M m) { _mm256_maskstore_ps(p, _mm256_castps_si256(m), v); }
  static void stream(float* p, V v) { _mm256_stream_ps(p, v); }
  static M all() { return _mm256_castsi256_ps(_mm256_set1_epi32(-1)); }
  static M first(std::size_t lanes) {
    return _mm256_castsi256_ps(_mm256_cmpgt_epi32(_mm256_set1_epi32(static_cast<int>(lanes)),
                                                  _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7)));
  }
  static unsigned count(M m) { return static_cast<unsigned>(__builtin_popcount(static_cast<unsigned>(_mm256_movemask_ps(m)))); }

  static V set1(float x) { return _mm256_set1_ps(x); }
  static V zero() { return _mm256_setzero_ps(); }
  static V add(V a, V b) { return _mm256_add_ps(a, b); }
  static V sub(V a, V b) { return _mm256_sub_ps(a, b); }
  static V mul(V a, V b) { return _mm256_mul_ps(a, b); }
  static V div(V a, V b) { return _mm256_div_ps(a, b); }
  static V fmadd(V a, V b, V c) { return _mm256_fmadd_ps(a, b, c); }
  static V min(V a, V b) { return _mm256_min_ps(a, b); }
  static V max(V a, V b) { return _mm256_max_ps(a, b); }
  static M gt(V a, V b) { return _mm256_cmp_ps(a, b, _CMP_GT_OQ); }
  static M ge(V a, V b) { return _mm256_cmp_ps(a, b, _CMP_GE_OQ); }
  static M lt(V a, V b) { return _mm256_cmp_ps(a, b, _CMP_LT_OQ); }
  static M both(M a, M b) { return _mm256_and_ps(a, b); }
  static V select(M m, V t, V f) { return _mm256_blendv_ps(f, t, m); }

  static V exponent(V x) {
    const __m256i bits = _mm256_castps_si256(x);
    return _mm256_cvtepi32_ps(_mm256_sub_epi32(_mm256_srli_epi32(bits, 23), _mm256_set1_epi32(127)));
  }
  static V mantissa(V x) {
    const __m256i bits = _mm256_castps_si256(x);
    return _mm256_castsi256_ps(
        _mm256_or_si256(_mm256_and_si256(bits, _mm256_set1_epi32(0x007FFFFF)), _mm256_set1_epi32(0x3F800000)));
  }

  struct Sum {
    __m256d lo = _mm256_setzero_pd();
    __m256d hi = _mm256_setzero_pd();
  };
  static void accumulate(Sum& s, V v, M m) {
    const V kept = _mm256_and_ps(m, v);
    s.lo = _mm256_add_pd(s.lo, _mm256_cvtps_pd(_mm256_castps256_ps128(kept)));
    s.hi = _mm256_add_pd(s.hi, _mm256_cvtps_pd(_mm256_extractf128_ps(kept, 1)));
  }
  static double total(const Sum& s) {
    const __m256d v = _mm256_add_pd(s.lo, s.hi);
    const __m128d h = _mm_add_pd(_mm256_castpd256_pd128(v), _mm256_extractf128_pd(v, 1));
    return _mm_cvtsd_f64(_mm_add_sd(h, _mm_unpackhi_pd(h, h)));
  }
};
#endif

}  // namespace
}  // namespace evigrid::detail
