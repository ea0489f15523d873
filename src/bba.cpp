// The non-inline part of the BBA algebra: pignistic probability, Yager entropy, validity.
#include "evigrid/bba.hpp"

#include <cmath>

namespace evigrid {

namespace {
// −m·ln(pl), with 0·ln 0 = 0; pl ≥ m ≥ 0 for a valid BBA. pl is clamped to ≤ 1 so that a sum
// rounded just above 1 does not yield a negative term.
float neg_m_log_pl(float m, float pl) {
  if (!(m > 0.0F)) return 0.0F;
  return -m * std::log(std::min(pl, 1.0F));
}
}  // namespace

float pignistic_free(const Bba& m) {
  const float normal = 1.0F - m.empty;
  if (!(normal > 0.0F)) return 0.5F;
  return (m.free + 0.5F * m.omega) / normal;
}

float pignistic_occ(const Bba& m) {
  const float normal = 1.0F - m.empty;
  if (!(normal > 0.0F)) return 0.5F;
  return (m.occ + 0.5F * m.omega) / normal;
}

float entropy(const Bba& m) {
  return neg_m_log_pl(m.free, plausibility_free(m)) + neg_m_log_pl(m.occ, plausibility_occ(m)) +
         neg_m_log_pl(m.omega, 1.0F - m.empty);
}

bool is_valid(const Bba& m, float tol) {
  const float masses[] = {m.empty, m.free, m.occ, m.omega};
  for (float v : masses) {
    if (!std::isfinite(v) || v < -tol || v > 1.0F + tol) return false;
  }
  return std::fabs((m.empty + m.free + m.occ + m.omega) - 1.0F) <= tol;
}

}  // namespace evigrid
