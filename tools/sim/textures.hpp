// Procedural surface textures of the simulator: one tiling grey-level texture per material with a
// mip pyramid, so that distant surfaces are filtered alike in both cameras and block matching finds
// the same pattern left and right.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "tools/sim/scene.hpp"

namespace evigrid::sim {

class Texture {
 public:
  static constexpr int kSizeLog2 = 9;
  static constexpr int kSize = 1 << kSizeLog2;  // texels per side of level 0

  /// Texel size of level 0 on the surface [m].
  double texel_m = 0.01;
  /// levels[0] is kSize², levels[k] is (kSize >> k)²; values are brightness factors (mean ~1).
  std::vector<std::vector<float>> levels;

  /// Bilinear, wrapping, at surface coordinates (s, t) [m], with level from the pixel footprint [m].
  [[nodiscard]] float sample(double s_m, double t_m, double footprint_m) const;
  /// Fills the per-level tables sample() uses (after texel_m and levels are set).
  void prepare();

 private:
  std::array<double, kSizeLog2 + 1> scale_{};       // 1 / texel size of level k [1/m]
  std::array<double, kSizeLog2 + 1> level_from_{};  // ratio at which level k starts: 2^(k − 0.5)
};

/// The texture of a material (built once, deterministic, shared by all threads).
const Texture& texture_for(Material m);

}  // namespace evigrid::sim
