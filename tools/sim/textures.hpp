// Procedural surface textures of the simulator: one tiling grey-level texture per material with a
// mip pyramid, so that distant surfaces are filtered alike in both cameras and block matching finds
// the same pattern left and right.
#pragma once

#include <array>
#include <cmath>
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
  [[nodiscard]] float sample(double s_m, double t_m, double footprint_m) const {
    return sample_level(s_m, t_m, level_of(footprint_m));
  }
  /// The mip level for a pixel footprint [m]: round(log2(footprint / texel_m)) in [0, kSizeLog2].
  [[nodiscard]] int level_of(double footprint_m) const;
  /// Footprint / texel ratio at which level k (≥ 1) starts: 2^(k − 0.5).
  [[nodiscard]] double level_start(int k) const { return level_from_[static_cast<std::size_t>(k)]; }
  /// Bilinear, wrapping, at (s, t) [m] on a given level. Inline: it runs once per rendered pixel.
  [[nodiscard]] float sample_level(double s_m, double t_m, int level) const {
    const int n = kSize >> level;
    const double scale = scale_[static_cast<std::size_t>(level)];
    const double fs = s_m * scale - 0.5;
    const double ft = t_m * scale - 0.5;
    const double fl_s = std::floor(fs);
    const double fl_t = std::floor(ft);
    const float ws = static_cast<float>(fs - fl_s);
    const float wt = static_cast<float>(ft - fl_t);
    const int mask = n - 1;
    const int x0 = static_cast<int>(static_cast<std::int64_t>(fl_s) & mask);
    const int y0 = static_cast<int>(static_cast<std::int64_t>(fl_t) & mask);
    const int x1 = (x0 + 1) & mask;
    const int y1 = (y0 + 1) & mask;
    const float* img = levels[static_cast<std::size_t>(level)].data();
    const float* r0 = img + static_cast<std::size_t>(y0 * n);
    const float* r1 = img + static_cast<std::size_t>(y1 * n);
    const float a = r0[x0] + (r0[x1] - r0[x0]) * ws;
    const float b = r1[x0] + (r1[x1] - r1[x0]) * ws;
    return a + (b - a) * wt;
  }
  /// Fills the per-level tables sample() uses (after texel_m and levels are set).
  void prepare();

 private:
  std::array<double, kSizeLog2 + 1> scale_{};       // 1 / texel size of level k [1/m]
  std::array<double, kSizeLog2 + 1> level_from_{};  // ratio at which level k starts: 2^(k − 0.5)
};

/// The texture of a material (built once, deterministic, shared by all threads).
const Texture& texture_for(Material m);

}  // namespace evigrid::sim
