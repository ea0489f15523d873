// Portable path of the grid quality reduction: one loop that the compiler vectorises for the
// baseline ISA, with a branch-free polynomial ln (|error| < 1e-7 on (0, 1]) instead of std::log,
// and double accumulators. The unit is compiled with -fassociative-math (src/algebra.cmake) so that
// the compiler may split the sums over vector lanes; the result differs from the in-order scalar
// sum only by double rounding.
#include <bit>
#include <cstdint>

#include "src/grid_kernels.hpp"

namespace evigrid::detail {

namespace {

// ln x for x in [FLT_MIN, 1]: x = 2^e·m with m in [√½, √2), ln m = 2·atanh(s), s = (m−1)/(m+1),
// |s| ≤ 0.172, series to s⁹.
inline float ln_unit(float x) {
  const auto bits = std::bit_cast<std::uint32_t>(x);
  auto e = static_cast<float>(static_cast<std::int32_t>(bits >> 23) - 127);
  float m = std::bit_cast<float>((bits & 0x007FFFFFU) | 0x3F800000U);
  const bool big = m > 1.41421356F;
  m = big ? m * 0.5F : m;
  e = big ? e + 1.0F : e;
  const float s = (m - 1.0F) / (m + 1.0F);
  const float s2 = s * s;
  const float poly = 1.0F + s2 * (1.0F / 3.0F + s2 * (1.0F / 5.0F + s2 * (1.0F / 7.0F + s2 * (1.0F / 9.0F))));
  return e * 0.693147181F + 2.0F * s * poly;
}

// −m·ln pl with 0·ln 0 = 0, pl clamped to [FLT_MIN, 1] as in bba.cpp.
inline float term(float m, float pl) {
  pl = pl > 1.0F ? 1.0F : pl;
  pl = pl < kTotalConflictBelow ? kTotalConflictBelow : pl;
  return m > 0.0F ? -m * ln_unit(pl) : 0.0F;
}

}  // namespace

QualitySums quality_portable(const QualityArgs& p) {
  double se = 0.0, ss = 0.0, soe = 0.0, sos = 0.0;
  std::size_t count = 0;
  const std::size_t n = p.n;
  for (std::size_t i = 0; i < n; ++i) {
    const float me = p.empty[i], mf = p.free[i], mo = p.occ[i], mw = p.omega[i];
    const float e = (term(mf, mf + mw) + term(mo, mo + mw)) + term(mw, 1.0F - me);
    const float s = (mf + mo) + 0.5F * mw;
    const bool observed = mw < kObservedOmegaBelow;
    se += static_cast<double>(e);
    ss += static_cast<double>(s);
    soe += observed ? static_cast<double>(e) : 0.0;
    sos += observed ? static_cast<double>(s) : 0.0;
    count += observed ? 1U : 0U;
  }
  return QualitySums{se, ss, soe, sos, count};
}

}  // namespace evigrid::detail
