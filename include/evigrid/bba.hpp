// Basic belief assignments over Ω = {F, O} (free, occupied) and their algebra as free functions.
// Masses are float: grids hold millions of them and the fusion kernel streams them.
#pragma once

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

}  // namespace evigrid
