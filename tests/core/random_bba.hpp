// Seeded random BBAs and grids for the algebra, fusion-kernel and quality tests.
#pragma once

#include <cstddef>
#include <cstdint>
#include <random>

#include "evigrid/bba.hpp"
#include "evigrid/grid.hpp"

namespace evigrid::testing {

/// A valid BBA; with probability `special` one of the corner cases (vacuous, a certain singleton,
/// a Bayesian or partly empty BBA, masses with exact zeros), otherwise four uniform masses
/// normalised. m(∅) is drawn only when `with_empty`.
class RandomBba {
 public:
  explicit RandomBba(std::uint64_t seed, bool with_empty = true, double special = 0.2)
      : rng_(seed), with_empty_(with_empty), special_(special) {}

  Bba operator()() {
    std::uniform_real_distribution<float> u(0.0F, 1.0F);
    if (std::uniform_real_distribution<double>(0.0, 1.0)(rng_) < special_) {
      switch (std::uniform_int_distribution<int>(0, 5)(rng_)) {
        case 0: return kVacuous;
        case 1: return Bba{0.0F, 1.0F, 0.0F, 0.0F};
        case 2: return Bba{0.0F, 0.0F, 1.0F, 0.0F};
        case 3: {
          const float f = u(rng_);
          return Bba{0.0F, f, 1.0F - f, 0.0F};  // Bayesian
        }
        case 4: {
          const float o = u(rng_);
          return Bba{0.0F, 0.0F, o, 1.0F - o};  // a laser/stereo hit
        }
        default: {
          const float f = u(rng_);
          return Bba{0.0F, f, 0.0F, 1.0F - f};  // a laser free cell
        }
      }
    }
    const float e = with_empty_ ? 0.3F * u(rng_) : 0.0F;
    const float f = u(rng_), o = u(rng_), w = u(rng_);
    const float total = e + f + o + w;
    Bba m{e / total, f / total, o / total, 0.0F};
    m.omega = 1.0F - (m.empty + m.free + m.occ);
    return m;
  }

  EvidenceGrid grid(int width, int height) {
    EvidenceGrid g(GridGeometry{0.4, 0.0, 0.0, width, height, Frame::kVehicle});
    for (std::size_t i = 0; i < g.cells(); ++i) g.set(i, (*this)());
    return g;
  }

 private:
  std::mt19937_64 rng_;
  bool with_empty_;
  double special_;
};

}  // namespace evigrid::testing
