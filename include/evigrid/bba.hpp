// Basic belief assignments over Ω = {F, O} (free, occupied) and their algebra as free functions.
// Masses are float: grids hold millions of them and the fusion kernel streams them.
//
// The hot rules (conjunctive, Dempster, discounting) are inline so that the fusion kernels and the
// sensor models can use them in their loops; everything else lives in src/bba.cpp.
#pragma once

#include <algorithm>
#include <limits>

namespace evigrid {

/// m(∅), m(F), m(O), m(Ω). A valid BBA has every mass in [0, 1] and the four summing to 1.
struct Bba {
  float empty = 0.0F;
  float free = 0.0F;
  float occ = 0.0F;
  float omega = 1.0F;  // vacuous by default: total ignorance
  friend bool operator==(const Bba&, const Bba&) = default;
};

inline constexpr Bba kVacuous{0.0F, 0.0F, 0.0F, 1.0F};

/// Result of a combination: the combined BBA and the conflict mass K that the rule produced.
struct Combination {
  Bba m;
  float conflict = 0.0F;
};

/// Dempster's rule treats a combination as total conflict (K = 1) when the non-conflicting mass
/// m∩(F) + m∩(O) + m∩(Ω) is below this (the smallest normal float): normalising by it would no
/// longer be finite-and-meaningful. In exact arithmetic this is "1 − K = 0".
inline constexpr float kTotalConflictMass = std::numeric_limits<float>::min();

/// Unnormalised conjunctive rule (Smets' TBM; the seed's Eq. for m∩ on Ω = {F, O}):
///   m(F) = m1(F)m2(F) + m1(F)m2(Ω) + m1(Ω)m2(F)
///   m(O) = m1(O)m2(O) + m1(O)m2(Ω) + m1(Ω)m2(O)
///   m(Ω) = m1(Ω)m2(Ω)
///   m(∅) = K = m1(F)m2(O) + m1(O)m2(F) + m1(∅) + m2(∅) − m1(∅)m2(∅)
/// Inputs may carry m(∅) (an unnormalised map); the returned conflict is the whole m(∅) of the
/// result, inherited mass included (clamped to ≤ 1 against rounding). For the mass this update alone
/// generated use conflict_free_occ() + conflict_occ_free().
[[nodiscard]] inline Combination conjunctive(const Bba& a, const Bba& b) {
  Combination c;
  c.m.free = a.free * b.free + (a.free * b.omega + a.omega * b.free);
  c.m.occ = a.occ * b.occ + (a.occ * b.omega + a.omega * b.occ);
  c.m.omega = a.omega * b.omega;
  const float k = (a.free * b.occ + a.occ * b.free) + (a.empty + b.empty - a.empty * b.empty);
  c.m.empty = std::min(k, 1.0F);
  c.conflict = c.m.empty;
  return c;
}

/// The part of the conflict between a map cell and new evidence saying "something arrived":
/// C_FO = m_map(F)·m_new(O) (Moras et al.). Its mirror conflict_occ_free() says "something left".
[[nodiscard]] inline float conflict_free_occ(const Bba& map, const Bba& fresh) { return map.free * fresh.occ; }
[[nodiscard]] inline float conflict_occ_free(const Bba& map, const Bba& fresh) { return map.occ * fresh.free; }

/// Dempster's rule: the conjunctive rule, then normalisation by 1 − K. 1 − K is computed as the
/// non-conflicting mass m∩(F) + m∩(O) + m∩(Ω) (equal to 1 − K for valid inputs, but free of the
/// cancellation 1 − K suffers when K is near 1), with one reciprocal for the three masses.
/// Result: m(∅) = 0, conflict = K of the conjunctive step.
///
/// Total conflict (1 − K < kTotalConflictMass, e.g. m1(F) = 1 and m2(O) = 1): the two sources
/// contradict each other completely, so together they say nothing. Decided: the result is the
/// vacuous BBA (m(Ω) = 1) and conflict = 1 exactly, so a caller (temporal merge, change detection)
/// sees the conflict and the map is not poisoned by a NaN. Every fusion kernel path applies the
/// same rule.
[[nodiscard]] inline Combination dempster(const Bba& a, const Bba& b) {
  const Combination c = conjunctive(a, b);
  const float kept = c.m.free + c.m.occ + c.m.omega;
  if (!(kept >= kTotalConflictMass)) return Combination{kVacuous, 1.0F};
  const float r = 1.0F / kept;
  return Combination{Bba{0.0F, c.m.free * r, c.m.occ * r, c.m.omega * r}, c.conflict};
}

/// Discounting by reliability α ∈ [0, 1] (the seed's stereo discount by α_c):
///   m'(A) = α·m(A) for A ≠ Ω, m'(Ω) = 1 − Σ_{A≠Ω} m'(A).
/// α is clamped to [0, 1]; α = 1 returns the input (up to rounding of m(Ω)), α = 0 the vacuous BBA.
[[nodiscard]] inline Bba discount(const Bba& m, float alpha) {
  const float a = std::clamp(alpha, 0.0F, 1.0F);
  Bba d{a * m.empty, a * m.free, a * m.occ, 0.0F};
  d.omega = 1.0F - (d.empty + d.free + d.occ);
  return d;
}

/// Belief bel(A) = Σ_{∅≠B⊆A} m(B); plausibility pl(A) = Σ_{B∩A≠∅} m(B).
[[nodiscard]] inline float belief_free(const Bba& m) { return m.free; }
[[nodiscard]] inline float belief_occ(const Bba& m) { return m.occ; }
[[nodiscard]] inline float belief_omega(const Bba& m) { return m.free + m.occ + m.omega; }
[[nodiscard]] inline float plausibility_free(const Bba& m) { return m.free + m.omega; }
[[nodiscard]] inline float plausibility_occ(const Bba& m) { return m.occ + m.omega; }
[[nodiscard]] inline float plausibility_omega(const Bba& m) { return m.free + m.occ + m.omega; }

/// Pignistic probability BetP(A) = Σ_{B∋A} m(B) / (|B|·(1 − m(∅))) (Smets). With total m(∅) = 1
/// there is nothing to share: both return 0.5.
[[nodiscard]] float pignistic_free(const Bba& m);
[[nodiscard]] float pignistic_occ(const Bba& m);

/// Yager's entropy E = −Σ_{A∈{F,O,Ω}} m(A)·ln pl(A), pl(Ω) = 1 − m(∅); 0·ln 0 = 0. m(∅) contributes
/// no term (pl(∅) = 0 would make it infinite; Yager defines E on normal BBAs). E(vacuous) = 0,
/// E(certain singleton) = 0, E(m(F) = m(O) = ½) = ln 2. The grid reduction in quality.hpp uses the
/// same definition.
[[nodiscard]] float entropy(const Bba& m);

/// Yager's specificity S = Σ_{A≠∅} m(A)/|A| = m(F) + m(O) + m(Ω)/2. S(vacuous) = ½, S(singleton) = 1.
[[nodiscard]] inline float specificity(const Bba& m) { return m.free + m.occ + 0.5F * m.omega; }

/// Every mass finite and in [−tol, 1 + tol], and the four summing to 1 within tol.
[[nodiscard]] bool is_valid(const Bba& m, float tol = 1e-6F);

}  // namespace evigrid
