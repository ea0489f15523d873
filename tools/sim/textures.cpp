// Procedural textures: value noise octaves, bricks, paving slabs, windows. Fixed seeds: the look of
// a material never depends on the scene seed.
#include "tools/sim/textures.hpp"

#include <algorithm>
#include <cmath>
#include <random>

namespace evigrid::sim {

namespace {

constexpr int kN = Texture::kSize;

/// Tiling value noise of period kN texels with cells of `cell` texels, smooth interpolation.
void add_value_noise(std::vector<float>& img, int cell, float amplitude, std::mt19937& rng) {
  const int g = kN / cell;
  std::vector<float> lattice(static_cast<std::size_t>(g * g));
  std::uniform_real_distribution<float> u(-1.0F, 1.0F);
  for (float& v : lattice) v = u(rng);
  for (int y = 0; y < kN; ++y) {
    const float fy = static_cast<float>(y) / static_cast<float>(cell);
    const int y0 = static_cast<int>(fy) % g;
    const int y1 = (y0 + 1) % g;
    float ty = fy - std::floor(fy);
    ty = ty * ty * (3.0F - 2.0F * ty);
    for (int x = 0; x < kN; ++x) {
      const float fx = static_cast<float>(x) / static_cast<float>(cell);
      const int x0 = static_cast<int>(fx) % g;
      const int x1 = (x0 + 1) % g;
      float tx = fx - std::floor(fx);
      tx = tx * tx * (3.0F - 2.0F * tx);
      const auto at = [&](int xx, int yy) { return lattice[static_cast<std::size_t>(yy * g + xx)]; };
      const float a = at(x0, y0) + (at(x1, y0) - at(x0, y0)) * tx;
      const float b = at(x0, y1) + (at(x1, y1) - at(x0, y1)) * tx;
      img[static_cast<std::size_t>(y * kN + x)] += amplitude * (a + (b - a) * ty);
    }
  }
}

void add_octaves(std::vector<float>& img, std::mt19937& rng, float fine, float coarse) {
  add_value_noise(img, 2, fine, rng);
  add_value_noise(img, 4, fine * 0.8F, rng);
  add_value_noise(img, 16, coarse * 0.5F, rng);
  add_value_noise(img, 64, coarse, rng);
}

/// Rectangular windows (dark glass with a light frame) every `period` texels.
void add_windows(std::vector<float>& img, int period_x, int period_y, int w, int h) {
  for (int y = 0; y < kN; ++y) {
    for (int x = 0; x < kN; ++x) {
      const int px = x % period_x;
      const int py = y % period_y;
      const int ox = (period_x - w) / 2;
      const int oy = (period_y - h) / 2;
      float& v = img[static_cast<std::size_t>(y * kN + x)];
      if (px >= ox - 6 && px < ox + w + 6 && py >= oy - 6 && py < oy + h + 6) v = 1.25F + 0.1F * (v - 1.0F);
      if (px >= ox && px < ox + w && py >= oy && py < oy + h) v = 0.35F + 0.4F * (v - 1.0F);
    }
  }
}

Texture build(Material m) {
  Texture t;
  std::vector<float> img(static_cast<std::size_t>(kN * kN), 1.0F);
  std::mt19937 rng(1000U + static_cast<unsigned>(m));
  switch (m) {
    case Material::kRoad:
      t.texel_m = 0.01;
      add_octaves(img, rng, 0.22F, 0.12F);
      break;
    case Material::kPavement: {
      t.texel_m = 0.01;
      add_octaves(img, rng, 0.18F, 0.1F);
      for (int y = 0; y < kN; ++y) {
        for (int x = 0; x < kN; ++x) {
          if (x % 64 < 2 || y % 64 < 2) img[static_cast<std::size_t>(y * kN + x)] *= 0.55F;
        }
      }
      break;
    }
    case Material::kBrick: {
      t.texel_m = 0.01;
      std::uniform_real_distribution<float> shade(0.75F, 1.25F);
      std::vector<float> brick_shade(64 * 64);
      for (float& v : brick_shade) v = shade(rng);
      for (int y = 0; y < kN; ++y) {
        const int row = y / 8;  // 8 texels = 8 cm course
        for (int x = 0; x < kN; ++x) {
          const int xs = x + ((row % 2) ? 11 : 0);
          const int col = (xs / 22) % 64;
          const bool mortar = (y % 8) < 1 || (xs % 22) < 1;
          img[static_cast<std::size_t>(y * kN + x)] =
              mortar ? 1.35F : brick_shade[static_cast<std::size_t>((row % 64) * 64 + col)];
        }
      }
      add_value_noise(img, 2, 0.12F, rng);
      add_windows(img, 256, 256, 110, 150);
      break;
    }
    case Material::kPlaster:
      t.texel_m = 0.01;
      add_octaves(img, rng, 0.15F, 0.2F);
      add_windows(img, 256, 256, 120, 150);
      break;
    case Material::kGlass:
      t.texel_m = 0.02;
      add_octaves(img, rng, 0.08F, 0.35F);
      break;
    case Material::kCarPaint:
      t.texel_m = 0.01;
      add_octaves(img, rng, 0.12F, 0.15F);
      break;
    case Material::kMetal:
      t.texel_m = 0.005;
      add_octaves(img, rng, 0.2F, 0.1F);
      break;
    case Material::kTyre:
      t.texel_m = 0.005;
      add_octaves(img, rng, 0.3F, 0.1F);
      break;
    case Material::kCloth:
      t.texel_m = 0.005;
      add_octaves(img, rng, 0.25F, 0.15F);
      break;
    case Material::kSkin:
      t.texel_m = 0.005;
      add_octaves(img, rng, 0.12F, 0.1F);
      break;
    case Material::kWallTexture:
      t.texel_m = 0.01;
      add_octaves(img, rng, 0.35F, 0.3F);
      break;
  }
  for (float& v : img) v = std::clamp(v, 0.05F, 2.0F);
  t.levels.push_back(std::move(img));
  for (int k = 1; k <= Texture::kSizeLog2; ++k) {
    const int n = kN >> k;
    const std::vector<float>& prev = t.levels.back();
    std::vector<float> next(static_cast<std::size_t>(n * n));
    for (int y = 0; y < n; ++y) {
      for (int x = 0; x < n; ++x) {
        const auto p = [&](int xx, int yy) { return prev[static_cast<std::size_t>(yy * 2 * n + xx)]; };
        next[static_cast<std::size_t>(y * n + x)] =
            0.25F * (p(2 * x, 2 * y) + p(2 * x + 1, 2 * y) + p(2 * x, 2 * y + 1) + p(2 * x + 1, 2 * y + 1));
      }
    }
    t.levels.push_back(std::move(next));
  }
  t.prepare();
  return t;
}

}  // namespace

void Texture::prepare() {
  for (int k = 0; k <= kSizeLog2; ++k) {
    scale_[static_cast<std::size_t>(k)] = 1.0 / (texel_m * static_cast<double>(1 << k));
    level_from_[static_cast<std::size_t>(k)] = std::exp2(static_cast<double>(k) - 0.5);
  }
}

int Texture::level_of(double footprint_m) const {
  // Level round(log2(ratio)), clamped to [0, kSizeLog2]: the first k with ratio < 2^(k + 0.5).
  const double ratio = footprint_m / texel_m;
  int level = 0;
  while (level < kSizeLog2 && ratio >= level_from_[static_cast<std::size_t>(level) + 1]) ++level;
  return level;
}

const Texture& texture_for(Material m) {
  static const std::array<Texture, 11> all = [] {
    std::array<Texture, 11> a;
    for (int i = 0; i < 11; ++i) a[static_cast<std::size_t>(i)] = build(static_cast<Material>(i));
    return a;
  }();
  return all[static_cast<std::size_t>(m)];
}

}  // namespace evigrid::sim
