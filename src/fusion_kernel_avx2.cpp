// AVX2 path of the grid fusion kernel, 8 cells per step, the tail with masked loads/stores.
// Compiled with -mavx2 -mfma (src/algebra.cmake) and only called when the CPU reports both.
// Same operations, in the same order, as evigrid::dempster()/conjunctive() (no FMA; a true
// division), hence bit-identical to the scalar reference. See grid_kernels.hpp for why this unit
// uses nothing but intrinsics.
#include <immintrin.h>

#include "src/grid_kernels.hpp"

namespace evigrid::detail {

namespace {

constexpr std::size_t kWidth = 8;

template <bool kTail>
inline __m256 load(const float* p, __m256i m) {
  if constexpr (kTail) {
    return _mm256_maskload_ps(p, m);
  } else {
    return _mm256_loadu_ps(p);
  }
}

template <bool kTail, bool kStream>
inline void store(float* p, __m256 v, __m256i m) {
  if constexpr (kTail) {
    _mm256_maskstore_ps(p, m, v);
  } else if constexpr (kStream) {
    _mm256_stream_ps(p, v);
  } else {
    _mm256_storeu_ps(p, v);
  }
}

template <Rule kRule, bool kConflict, bool kStream, bool kTail>
inline void step(const FusionArgs& p, std::size_t i, __m256i m) {
  const __m256 ae = load<kTail>(p.a_empty + i, m), af = load<kTail>(p.a_free + i, m);
  const __m256 ao = load<kTail>(p.a_occ + i, m), aw = load<kTail>(p.a_omega + i, m);
  const __m256 be = load<kTail>(p.b_empty + i, m), bf = load<kTail>(p.b_free + i, m);
  const __m256 bo = load<kTail>(p.b_occ + i, m), bw = load<kTail>(p.b_omega + i, m);
  const __m256 one = _mm256_set1_ps(1.0F);
  const __m256 f = _mm256_add_ps(_mm256_mul_ps(af, bf), _mm256_add_ps(_mm256_mul_ps(af, bw), _mm256_mul_ps(aw, bf)));
  const __m256 o = _mm256_add_ps(_mm256_mul_ps(ao, bo), _mm256_add_ps(_mm256_mul_ps(ao, bw), _mm256_mul_ps(aw, bo)));
  const __m256 w = _mm256_mul_ps(aw, bw);
  const __m256 k_raw = _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(af, bo), _mm256_mul_ps(ao, bf)),
                                     _mm256_sub_ps(_mm256_add_ps(ae, be), _mm256_mul_ps(ae, be)));
  // (k > 1) ? 1 : k, as std::min(k, 1.0F) in bba.hpp.
  const __m256 k = _mm256_blendv_ps(k_raw, one, _mm256_cmp_ps(k_raw, one, _CMP_GT_OQ));
  if constexpr (kRule == Rule::kConjunctive) {
    store<kTail, kStream>(p.out_empty + i, k, m);
    store<kTail, kStream>(p.out_free + i, f, m);
    store<kTail, kStream>(p.out_occ + i, o, m);
    store<kTail, kStream>(p.out_omega + i, w, m);
    if constexpr (kConflict) store<kTail, kStream>(p.conflict + i, k, m);
  } else {
    const __m256 kept = _mm256_add_ps(_mm256_add_ps(f, o), w);
    const __m256 ok = _mm256_cmp_ps(kept, _mm256_set1_ps(kTotalConflictBelow), _CMP_GE_OQ);
    const __m256 r = _mm256_div_ps(one, _mm256_blendv_ps(one, kept, ok));
    store<kTail, kStream>(p.out_empty + i, _mm256_setzero_ps(), m);
    store<kTail, kStream>(p.out_free + i, _mm256_and_ps(ok, _mm256_mul_ps(f, r)), m);
    store<kTail, kStream>(p.out_occ + i, _mm256_and_ps(ok, _mm256_mul_ps(o, r)), m);
    store<kTail, kStream>(p.out_omega + i, _mm256_blendv_ps(one, _mm256_mul_ps(w, r), ok), m);
    if constexpr (kConflict) store<kTail, kStream>(p.conflict + i, _mm256_blendv_ps(one, k, ok), m);
  }
}

template <Rule kRule, bool kConflict, bool kStream>
void fuse_loop(const FusionArgs& p) {
  std::size_t i = 0;
  for (; i + kWidth <= p.n; i += kWidth) step<kRule, kConflict, kStream, false>(p, i, _mm256_setzero_si256());
  if (i < p.n) {
    const __m256i lanes = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
    const __m256i m = _mm256_cmpgt_epi32(_mm256_set1_epi32(static_cast<int>(p.n - i)), lanes);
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

void fuse_avx2(const FusionArgs& p, Rule rule) {
  if (rule == Rule::kDempster) {
    fuse_rule<Rule::kDempster>(p);
  } else {
    fuse_rule<Rule::kConjunctive>(p);
  }
}

}  // namespace evigrid::detail
