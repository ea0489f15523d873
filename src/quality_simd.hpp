// The vector grid-quality reduction, written once over the Ops of simd_ops.hpp and instantiated by
// quality_avx2.cpp and quality_avx512.cpp: per cell Yager's entropy (with a polynomial ln, as in
// quality_portable.cpp, |error| < 1e-7 on (0, 1]) and specificity, widened to double before they are
// summed; the tail with masked loads. Internal linkage only (see simd_ops.hpp).
#pragma once

#include "src/grid_kernels.hpp"
#include "src/simd_ops.hpp"

namespace evigrid::detail {
namespace {

// ln x for x in [FLT_MIN, 1]: x = 2^e·m with m in [√½, √2), ln m = 2·atanh(s), s = (m−1)/(m+1),
// |s| ≤ 0.172, series to s⁹.
template <class Ops>
inline typename Ops::V ln_unit(typename Ops::V x) {
  using V = typename Ops::V;
  V e = Ops::exponent(x);
  V m = Ops::mantissa(x);
  const auto big = Ops::gt(m, Ops::set1(1.41421356F));
  m = Ops::select(big, Ops::mul(m, Ops::set1(0.5F)), m);
  e = Ops::select(big, Ops::add(e, Ops::set1(1.0F)), e);
  const V one = Ops::set1(1.0F);
  const V s = Ops::div(Ops::sub(m, one), Ops::add(m, one));
  const V s2 = Ops::mul(s, s);
  V poly = Ops::set1(1.0F / 9.0F);
  poly = Ops::fmadd(poly, s2, Ops::set1(1.0F / 7.0F));
  poly = Ops::fmadd(poly, s2, Ops::set1(1.0F / 5.0F));
  poly = Ops::fmadd(poly, s2, Ops::set1(1.0F / 3.0F));
  poly = Ops::fmadd(poly, s2, one);
  return Ops::fmadd(e, Ops::set1(0.693147181F), Ops::mul(Ops::add(s, s), poly));
}

// −m·ln pl with 0·ln 0 = 0, pl clamped to [FLT_MIN, 1] as in bba.cpp.
template <class Ops>
inline typename Ops::V neg_m_ln_pl(typename Ops::V m, typename Ops::V pl) {
  pl = Ops::max(Ops::min(pl, Ops::set1(1.0F)), Ops::set1(kTotalConflictBelow));
  return Ops::select(Ops::gt(m, Ops::zero()), Ops::mul(Ops::sub(Ops::zero(), m), ln_unit<Ops>(pl)), Ops::zero());
}

template <class Ops>
struct QualityAcc {
  typename Ops::Sum entropy, specificity, observed_entropy, observed_specificity;
  std::size_t observed = 0;
};

template <class Ops, bool kTail>
inline void quality_step(QualityAcc<Ops>& acc, const QualityArgs& p, std::size_t i, typename Ops::M lanes) {
  using V = typename Ops::V;
  const auto load = [&](const float* src) {
    if constexpr (kTail) {
      return Ops::load(src + i, lanes);  // masked-off lanes read as 0
    } else {
      return Ops::load(src + i);
    }
  };
  const V me = load(p.empty), mf = load(p.free), mo = load(p.occ), mw = load(p.omega);
  const V e = Ops::add(Ops::add(neg_m_ln_pl<Ops>(mf, Ops::add(mf, mw)), neg_m_ln_pl<Ops>(mo, Ops::add(mo, mw))),
                       neg_m_ln_pl<Ops>(mw, Ops::sub(Ops::set1(1.0F), me)));
  const V s = Ops::add(Ops::add(mf, mo), Ops::mul(Ops::set1(0.5F), mw));
  const auto observed = Ops::both(lanes, Ops::lt(mw, Ops::set1(kObservedOmegaBelow)));
  Ops::accumulate(acc.entropy, e, lanes);
  Ops::accumulate(acc.specificity, s, lanes);
  Ops::accumulate(acc.observed_entropy, e, observed);
  Ops::accumulate(acc.observed_specificity, s, observed);
  acc.observed += Ops::count(observed);
}

template <class Ops>
QualitySums quality_simd(const QualityArgs& p) {
  QualityAcc<Ops> acc;
  std::size_t i = 0;
  for (; i + Ops::kWidth <= p.n; i += Ops::kWidth) quality_step<Ops, false>(acc, p, i, Ops::all());
  if (i < p.n) quality_step<Ops, true>(acc, p, i, Ops::first(p.n - i));
  return QualitySums{Ops::total(acc.entropy), Ops::total(acc.specificity), Ops::total(acc.observed_entropy),
                     Ops::total(acc.observed_specificity), acc.observed};
}

}  // namespace
}  // namespace evigrid::detail
