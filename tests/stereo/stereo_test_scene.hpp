// Test-only stereo renderer: a rectified pair of a textured flat road and textured axis-aligned
// boxes at known positions, seen by a camera at a known height and pitch. Ray cast per pixel, so
// the geometry is exact; deterministic (seeded noise). Used until the simulator's renderer lands,
// and kept for cases the simulator does not stage (pure pitch, a bare box at an exact range).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "evigrid/grid.hpp"
#include "evigrid/messages.hpp"
#include "evigrid/stereo_params.hpp"

namespace evigrid::test {

/// A box in the level frame of the camera (origin under... at the left camera, x forward
/// horizontal, y right, heights above the road).
struct TestBox {
  double x0_m, x1_m;            // forward extent (x0 = front face)
  double y0_m, y1_m;            // lateral extent (y right)
  double z_low_m, z_high_m;     // height above the road of its bottom and top
};

struct TestScene {
  StereoCamera camera;          // size, f, principal point, baseline; nominal height/pitch are the truth
  std::vector<TestBox> boxes;
  bool textured_ground = true;  // false: a flat grey road (no texture at all)
  double noise_sigma = 1.5;     // grey levels
  std::uint64_t seed = 7;
};

namespace detail {

inline double hash01(std::int64_t a, std::int64_t b, std::int64_t c) {
  std::uint64_t h = static_cast<std::uint64_t>(a) * 0x9E3779B97F4A7C15ULL ^
                    static_cast<std::uint64_t>(b) * 0xC2B2AE3D27D4EB4FULL ^
                    static_cast<std::uint64_t>(c) * 0x165667B19E3779F9ULL;
  h ^= h >> 29;
  h *= 0xBF58476D1CE4E5B9ULL;
  h ^= h >> 32;
  return static_cast<double>(h & 0xFFFFFF) / static_cast<double>(0xFFFFFF);
}

/// Smooth value noise on a 2-D surface coordinate, two octaves (fine 4 cm, coarse 25 cm).
inline double texture(double s, double t, int salt) {
  auto octave = [&](double cell, int k) {
    const double fs = s / cell, ft = t / cell;
    const auto is = static_cast<std::int64_t>(std::floor(fs));
    const auto it = static_cast<std::int64_t>(std::floor(ft));
    const double a = fs - static_cast<double>(is), b = ft - static_cast<double>(it);
    const double v00 = hash01(is, it, salt * 7 + k), v10 = hash01(is + 1, it, salt * 7 + k);
    const double v01 = hash01(is, it + 1, salt * 7 + k), v11 = hash01(is + 1, it + 1, salt * 7 + k);
    return (v00 * (1 - a) + v10 * a) * (1 - b) + (v01 * (1 - a) + v11 * a) * b;
  };
  return 0.6 * octave(0.04, 1) + 0.4 * octave(0.25, 2);
}

/// Grey level seen along a ray from `o` with direction `d` (level frame, z down, road at z = h).
inline double shade(const TestScene& sc, const double o[3], const double d[3]) {
  const double h = sc.camera.nominal_height_m;
  double best_t = std::numeric_limits<double>::infinity();
  double value = 200.0;  // sky: flat
  for (std::size_t bi = 0; bi < sc.boxes.size(); ++bi) {
    const TestBox& b = sc.boxes[bi];
    const double lo[3] = {b.x0_m, b.y0_m, h - b.z_high_m};
    const double hi[3] = {b.x1_m, b.y1_m, h - b.z_low_m};
    double tmin = 0.0, tmax = best_t;
    int axis = -1;
    bool hit = true;
    for (int k = 0; k < 3 && hit; ++k) {
      if (std::abs(d[k]) < 1e-12) {
        if (o[k] < lo[k] || o[k] > hi[k]) hit = false;
        continue;
      }
      double t1 = (lo[k] - o[k]) / d[k], t2 = (hi[k] - o[k]) / d[k];
      if (t1 > t2) std::swap(t1, t2);
      if (t1 > tmin) {
        tmin = t1;
        axis = k;
      }
      tmax = std::min(tmax, t2);
      if (tmin > tmax) hit = false;
    }
    if (!hit || axis < 0 || tmin >= best_t) continue;
    best_t = tmin;
    const double p[3] = {o[0] + tmin * d[0], o[1] + tmin * d[1], o[2] + tmin * d[2]};
    // Texture on the two coordinates spanning the face that was hit.
    const double s = axis == 0 ? p[1] : p[0];
    const double t = axis == 2 ? p[1] : p[2];
    value = 30.0 + 195.0 * texture(s, t, 3 + static_cast<int>(bi));
  }
  if (d[2] > 1e-9) {
    const double t = (h - o[2]) / d[2];
    if (t > 0 && t < best_t) {
      const double x = o[0] + t * d[0], y = o[1] + t * d[1];
      value = sc.textured_ground ? 60.0 + 120.0 * texture(x, y, 1) : 110.0;
    }
  }
  return value;
}

}  // namespace detail

/// Renders the rectified pair (mono, or a grey Bayer mosaic when `bayer`: every site carries the
/// grey level, so any pattern demosaics to the same grey).
inline StereoPair render_test_pair(const TestScene& sc, bool bayer = false) {
  const StereoCamera& cam = sc.camera;
  const double th = cam.nominal_pitch_rad;  // optical axis below the horizon
  const double c = std::cos(th), s = std::sin(th);
  std::mt19937_64 rng(sc.seed);
  std::normal_distribution<double> noise(0.0, sc.noise_sigma);
  StereoPair pair;
  pair.format = bayer ? PixelFormat::kBayerGB8 : PixelFormat::kMono8;
  pair.left.create(cam.height, cam.width, CV_8UC1);
  pair.right.create(cam.height, cam.width, CV_8UC1);
  for (int view = 0; view < 2; ++view) {
    cv::Mat& img = view == 0 ? pair.left : pair.right;
    const double o[3] = {0.0, view == 0 ? 0.0 : cam.baseline_m, 0.0};
    for (int v = 0; v < cam.height; ++v) {
      auto* row = img.ptr<std::uint8_t>(v);
      for (int u = 0; u < cam.width; ++u) {
        // Camera frame ray (x forward, y right, z down), then pitched down by θ into the level frame.
        const double fx = 1.0, fy = (u - cam.cx_px) / cam.f_px, fz = (v - cam.cy_px) / cam.f_px;
        const double d[3] = {c * fx - s * fz, fy, s * fx + c * fz};
        const double g = detail::shade(sc, o, d) + noise(rng);
        row[u] = static_cast<std::uint8_t>(std::clamp(std::lround(g), 0L, 255L));
      }
    }
  }
  return pair;
}

/// A camera for tests: the XB3 geometry scaled to `width` (keeps the field of view).
inline StereoCamera test_camera(int width, double height_m, double pitch_rad) {
  StereoCamera cam;
  const double k = width / 1280.0;
  cam.width = width;
  cam.height = static_cast<int>(std::lround(960 * k));
  cam.f_px = 983.044006 * k;
  cam.cx_px = (643.646973 + 0.5) * k - 0.5;
  cam.cy_px = (493.378998 + 0.5) * k - 0.5;
  cam.baseline_m = 0.239983;
  cam.nominal_height_m = height_m;
  cam.nominal_pitch_rad = pitch_rad;
  return cam;
}

/// The local grid of the mapping core's defaults (0.4 m, x −10…50 m, y ±25 m, 150 × 125 cells).
inline GridGeometry test_local_geometry() {
  GridGeometry g;
  g.resolution_m = 0.4;
  g.origin_x_m = -10.0;
  g.origin_y_m = -25.0;
  g.width = 150;
  g.height = 125;
  return g;
}

/// Occupied mass summed over the cells whose centre lies in [x0, x1] × [y0, y1] (vehicle frame).
/// Calls f(bba) for every cell of sg whose centre lies in [x0, x1] × [y0, y1] (vehicle frame).
template <class F>
void for_cells_in(const EvidenceGrid& sg, double x0, double x1, double y0, double y1, F&& f) {
  const GridGeometry& g = sg.geometry();
  for (int iy = 0; iy < g.height; ++iy) {
    for (int ix = 0; ix < g.width; ++ix) {
      const double x = g.centre_x(ix), y = g.centre_y(iy);
      if (x >= x0 && x <= x1 && y >= y0 && y <= y1) f(sg.at(CellIndex{ix, iy}));
    }
  }
}

inline double occ_sum_in(const EvidenceGrid& sg, double x0, double x1, double y0, double y1) {
  double s = 0;
  for_cells_in(sg, x0, x1, y0, y1, [&](const Bba& m) { s += m.occ; });
  return s;
}

}  // namespace evigrid::test
