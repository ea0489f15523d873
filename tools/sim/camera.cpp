// The stereo renderer: box and cylinder faces are clipped, projected and scan-converted into a
// z-buffer per band of rows (in parallel over bands), the road plane is solved analytically per
// pixel, and only the visible surface of each pixel is shaded (deferred shading: one texture lookup
// per pixel). Images are rectified pinhole views (the simulator writes rectified images).
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "evigrid/parallel_chunks.hpp"
#include "tools/sim/render.hpp"
#include "tools/sim/textures.hpp"

namespace evigrid::sim {

namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;
using Eigen::Vector3f;

constexpr double kNear = 0.1;  // near clipping plane [m]
constexpr int kBandRows = 16;

struct MipThresholds;

struct Face {
  int object_id = 0;
  Material material = Material::kPlaster;
  const Texture* texture = nullptr;  // texture_for(material), looked up once per face
  const MipThresholds* mip = nullptr;  // the texture's level thresholds for this camera
  Vector3f rgb;       // base colour × diffuse lighting
  Vector3d n;         // unit normal, camera frame
  double c = 0.0;     // n · p for points p of the face (camera frame)
  Vector3d tex_o, tex_a, tex_b;  // texture origin and unit axes, camera frame
  std::vector<Vector2d> poly;    // screen polygon (u, v)
  double v_min = 0.0, v_max = 0.0, u_min = 0.0, u_max = 0.0;
};

struct Intrinsics {
  double fx, fy, cx, cy;
  int width, height;
};

const Vector3d& sun_direction() {
  static const Vector3d sun = Vector3d(0.35, 0.45, -0.82).normalized();  // towards the sun, z down
  return sun;
}

float diffuse(const Vector3d& n_scene) {
  return static_cast<float>(0.5 + 0.5 * std::max(0.0, n_scene.dot(sun_direction())));
}

/// Clips a camera-frame polygon against x ≥ kNear and projects it.
bool clip_and_project(const std::array<Vector3d, 16>& in, int n_in, const Intrinsics& k, Face& f) {
  std::array<Vector3d, 20> out;
  int n_out = 0;
  for (int i = 0; i < n_in; ++i) {
    const Vector3d& a = in[static_cast<std::size_t>(i)];
    const Vector3d& b = in[static_cast<std::size_t>((i + 1) % n_in)];
    const bool ina = a.x() >= kNear;
    const bool inb = b.x() >= kNear;
    if (ina) out[static_cast<std::size_t>(n_out++)] = a;
    if (ina != inb) {
      const double t = (kNear - a.x()) / (b.x() - a.x());
      out[static_cast<std::size_t>(n_out++)] = a + t * (b - a);
    }
  }
  if (n_out < 3) return false;
  f.poly.resize(static_cast<std::size_t>(n_out));
  f.u_min = f.v_min = std::numeric_limits<double>::infinity();
  f.u_max = f.v_max = -std::numeric_limits<double>::infinity();
  for (int i = 0; i < n_out; ++i) {
    const Vector3d& p = out[static_cast<std::size_t>(i)];
    const Vector2d uv(k.cx + k.fx * p.y() / p.x(), k.cy + k.fy * p.z() / p.x());
    f.poly[static_cast<std::size_t>(i)] = uv;
    f.u_min = std::min(f.u_min, uv.x());
    f.u_max = std::max(f.u_max, uv.x());
    f.v_min = std::min(f.v_min, uv.y());
    f.v_max = std::max(f.v_max, uv.y());
  }
  return f.u_max >= -1.0 && f.u_min <= k.width && f.v_max >= -1.0 && f.v_min <= k.height;
}

/// Adds one planar face given by its scene-frame corners (counter-clockwise or not: the normal is
/// given), if it faces the camera and is in view.
void add_face(const std::array<Vector3d, 16>& corners_scene, int n, const Vector3d& normal_scene,
              const Vector3d& tex_a_scene, const Vector3d& tex_b_scene, const Pose3& camera_scene,
              const Intrinsics& k, int object_id, const Primitive& prim, std::vector<Face>& faces) {
  std::array<Vector3d, 16> cam;
  for (int i = 0; i < n; ++i) cam[static_cast<std::size_t>(i)] = camera_scene * corners_scene[static_cast<std::size_t>(i)];
  const Eigen::Matrix3d r = camera_scene.linear();
  const Vector3d nc = r * normal_scene;
  if (nc.dot(cam[0]) >= 0.0) return;  // back face
  Face f;
  if (!clip_and_project(cam, n, k, f)) return;
  f.object_id = object_id;
  f.material = prim.material;
  f.texture = &texture_for(prim.material);
  f.rgb = prim.rgb * diffuse(normal_scene);
  f.n = nc;
  f.c = nc.dot(cam[0]);
  f.tex_o = cam[0];
  f.tex_a = r * tex_a_scene;
  f.tex_b = r * tex_b_scene;
  faces.push_back(std::move(f));
}

void collect_faces(const Scene& s, double t_s, const Pose3& scene_camera, const Intrinsics& k,
                   std::vector<Face>& faces) {
  const Pose3 camera_scene = scene_camera.inverse();
  const Vector3d cam_pos = scene_camera.translation();
  const Vector3d cam_fwd = scene_camera.linear().col(0);
  std::array<Vector3d, 16> poly;
  for (const SceneObject& o : s.objects) {
    const Pose2 pose = object_pose(o, t_s);
    // Whole object behind the camera: skip.
    const Vector3d rel(pose.x_m - cam_pos.x(), pose.y_m - cam_pos.y(), 0.0);
    if (o.bound_radius_m > 0.0 && rel.dot(cam_fwd) < -o.bound_radius_m - 1.0) continue;
    const Pose3 scene_body = body_to_scene(pose);
    for (const Primitive& p : o.parts) {
      if (p.kind == Primitive::Kind::kBox) {
        const Pose3 scene_prim = scene_body * pose_from_xyzrpy(p.centre_m.x(), p.centre_m.y(), p.centre_m.z(), 0, 0, p.yaw_rad);
        const Eigen::Matrix3d r = scene_prim.linear();
        const Vector3d h = p.half_m;
        auto corner = [&](double sx, double sy, double sz) {
          return Vector3d(scene_prim * Vector3d(sx * h.x(), sy * h.y(), sz * h.z()));
        };
        // Each face: 4 corners, outward normal, texture axes (horizontal in-face axis, then down).
        struct Spec {
          std::array<std::array<double, 3>, 4> c;
          Vector3d n, a, b;
        };
        const std::array<Spec, 6> specs = {{
            {{{{1, -1, -1}, {1, 1, -1}, {1, 1, 1}, {1, -1, 1}}}, Vector3d::UnitX(), Vector3d::UnitY(), Vector3d::UnitZ()},
            {{{{-1, 1, -1}, {-1, -1, -1}, {-1, -1, 1}, {-1, 1, 1}}}, -Vector3d::UnitX(), -Vector3d::UnitY(), Vector3d::UnitZ()},
            {{{{1, 1, -1}, {-1, 1, -1}, {-1, 1, 1}, {1, 1, 1}}}, Vector3d::UnitY(), -Vector3d::UnitX(), Vector3d::UnitZ()},
            {{{{-1, -1, -1}, {1, -1, -1}, {1, -1, 1}, {-1, -1, 1}}}, -Vector3d::UnitY(), Vector3d::UnitX(), Vector3d::UnitZ()},
            {{{{-1, -1, -1}, {1, -1, -1}, {1, 1, -1}, {-1, 1, -1}}}, -Vector3d::UnitZ(), Vector3d::UnitX(), Vector3d::UnitY()},
            {{{{-1, -1, 1}, {-1, 1, 1}, {1, 1, 1}, {1, -1, 1}}}, Vector3d::UnitZ(), Vector3d::UnitX(), Vector3d::UnitY()},
        }};
        for (const Spec& sp : specs) {
          // The bottom face of a part standing on the road is never visible.
          if (sp.n.z() > 0.5 && p.centre_m.z() + h.z() > -1e-3) continue;
          for (int i = 0; i < 4; ++i) {
            const auto& c = sp.c[static_cast<std::size_t>(i)];
            poly[static_cast<std::size_t>(i)] = corner(c[0], c[1], c[2]);
          }
          add_face(poly, 4, r * sp.n, r * sp.a, r * sp.b, camera_scene, k, o.id, p, faces);
        }
      } else {
        const Vector3d centre = scene_body * p.centre_m;
        const double rad = p.half_m.x();
        const double hz = p.half_m.z();
        constexpr int kSides = 12;
        for (int i = 0; i < kSides; ++i) {
          const double a0 = 2.0 * 3.14159265358979323846 * i / kSides;
          const double a1 = 2.0 * 3.14159265358979323846 * (i + 1) / kSides;
          const double am = 0.5 * (a0 + a1);
          const Vector3d e0(std::cos(a0), std::sin(a0), 0.0), e1(std::cos(a1), std::sin(a1), 0.0);
          poly[0] = centre + rad * e0 + Vector3d(0, 0, -hz);
          poly[1] = centre + rad * e1 + Vector3d(0, 0, -hz);
          poly[2] = centre + rad * e1 + Vector3d(0, 0, hz);
          poly[3] = centre + rad * e0 + Vector3d(0, 0, hz);
          const Vector3d n(std::cos(am), std::sin(am), 0.0);
          add_face(poly, 4, n, (e1 - e0).normalized(), Vector3d::UnitZ(), camera_scene, k, o.id, p, faces);
        }
        for (int cap = 0; cap < 2; ++cap) {
          const double z = cap == 0 ? -hz : hz;
          if (cap == 1 && centre.z() + hz > -1e-3) continue;  // bottom on the road
          for (int i = 0; i < kSides; ++i) {
            const int j = cap == 0 ? i : kSides - 1 - i;
            const double a = 2.0 * 3.14159265358979323846 * j / kSides;
            poly[static_cast<std::size_t>(i)] = centre + Vector3d(rad * std::cos(a), rad * std::sin(a), z);
          }
          add_face(poly, kSides, Vector3d(0, 0, cap == 0 ? -1.0 : 1.0), Vector3d::UnitX(), Vector3d::UnitY(),
                   camera_scene, k, o.id, p, faces);
        }
      }
    }
  }
}

Intrinsics intrinsics_of(const Scene& s) {
  const StereoModel& m = s.calib.stereo_model;
  return Intrinsics{m.fx_px, m.fy_px, m.cx_px, m.cy_px, m.width, m.height};
}

/// The squared level thresholds of one texture for one focal length: level k + 1 is passed when
/// a² ≥ k2[k + 1]·c for a pixel footprint a / (fx·√c) [m] (k2[j] = (2^(j − 0.5)·texel·fx)²).
struct MipThresholds {
  const Texture* texture = nullptr;
  double fx = 0.0;
  std::array<double, Texture::kSizeLog2 + 1> k2{};
};

MipThresholds mip_thresholds(const Texture& t, double fx) {
  MipThresholds m;
  m.texture = &t;
  m.fx = fx;
  for (int j = 1; j <= Texture::kSizeLog2; ++j) {
    const double x = t.level_start(j) * t.texel_m * fx;
    m.k2[static_cast<std::size_t>(j)] = x * x;
  }
  return m;
}

/// The mip level Texture::level_of(a / (fx·√c)) gives, for a, c > 0, decided without the square
/// root and the two divisions: squared comparisons against the thresholds, and only a comparison
/// within a relative 1e-9 of its threshold (far above the ~1e-15 rounding of either form) falls
/// back to the exact footprint, so the level is the same bit for bit.
inline int mip_level(const MipThresholds& m, double a, double c) {
  const double a2 = a * a;
  int level = 0;
  while (level < Texture::kSizeLog2) {
    const double rhs = m.k2[static_cast<std::size_t>(level) + 1] * c;
    if (a2 < rhs * (1.0 - 1e-9)) return level;
    if (a2 < rhs * (1.0 + 1e-9)) return m.texture->level_of(a / (m.fx * std::sqrt(c)));
    ++level;
  }
  return level;
}

/// Per-material thresholds for the camera's fx (texture_for order); 110 products per view.
std::array<MipThresholds, 11> mip_table(double fx) {
  std::array<MipThresholds, 11> table;
  for (int i = 0; i < 11; ++i) {
    table[static_cast<std::size_t>(i)] = mip_thresholds(texture_for(static_cast<Material>(i)), fx);
  }
  return table;
}

/// One rendered row: linear RGB in [0, 1] without noise, depth along the optical axis (0 sky) and
/// object id per pixel.
struct RowOut {
  const Vector3f* rgb;
  const float* depth;
  const int* id;
};

/// Renders a view; calls emit(v, row) once per row, rows of one band in order, bands in parallel.
template <class Emit>
void render_rows(const Scene& s, double t_s, const Pose3& scene_camera, const Emit& emit) {
  const Intrinsics k = intrinsics_of(s);
  std::vector<Face> faces;
  faces.reserve(4096);
  collect_faces(s, t_s, scene_camera, k, faces);
  const std::array<MipThresholds, 11> mips = mip_table(k.fx);
  for (Face& f : faces) f.mip = &mips[static_cast<std::size_t>(f.material)];
  const MipThresholds& road_mip = mips[static_cast<std::size_t>(Material::kRoad)];
  const MipThresholds& pave_mip = mips[static_cast<std::size_t>(Material::kPavement)];
  // Per-column ray slope (u − cx)/fx: the same expression as per pixel, evaluated once per column.
  std::vector<double> du(static_cast<std::size_t>(k.width));
  for (int u = 0; u < k.width; ++u) du[static_cast<std::size_t>(u)] = (u - k.cx) / k.fx;
  const Eigen::Matrix3d r = scene_camera.linear();
  const Vector3d cam_pos = scene_camera.translation();
  const int bands = (k.height + kBandRows - 1) / kBandRows;
  const Texture& road = texture_for(Material::kRoad);
  const Texture& pavement = texture_for(Material::kPavement);
  const Vector3f road_rgb(0.36F, 0.36F, 0.38F), pave_rgb(0.58F, 0.56F, 0.52F), line_rgb(0.9F, 0.9F, 0.88F);
  const float ground_light = diffuse(-Vector3d::UnitZ());
  // One band per chunk (its own scratch rows): the bands are independent, the image the same for any
  // thread count; parallel_chunks keeps the renderer checkable under ThreadSanitizer.
  evigrid::detail::parallel_chunks(bands, [&](int band) {
    std::vector<const Face*> band_faces;
    std::vector<float> depth(static_cast<std::size_t>(k.width));
    std::vector<int> fid(static_cast<std::size_t>(k.width));
    std::vector<Vector3f> out_rgb(static_cast<std::size_t>(k.width));
    std::vector<float> out_depth(static_cast<std::size_t>(k.width));
    std::vector<int> out_id(static_cast<std::size_t>(k.width));
    const int v0 = band * kBandRows;
    const int v1 = std::min(k.height, v0 + kBandRows);
    for (const Face& f : faces) {
      if (f.v_max >= v0 - 1 && f.v_min <= v1) band_faces.push_back(&f);
    }
    for (int v = v0; v < v1; ++v) {
      std::fill(depth.begin(), depth.end(), std::numeric_limits<float>::infinity());
      std::fill(fid.begin(), fid.end(), -1);
      const double dv = (v - k.cy) / k.fy;
      for (std::size_t fi = 0; fi < band_faces.size(); ++fi) {
        const Face& f = *band_faces[fi];
        if (v < f.v_min || v > f.v_max) continue;
        double umin = std::numeric_limits<double>::infinity(), umax = -umin;
        const std::size_t n = f.poly.size();
        for (std::size_t i = 0; i < n; ++i) {
          const Vector2d& a = f.poly[i];
          const Vector2d& b = f.poly[(i + 1) % n];
          if ((a.y() <= v && b.y() >= v) || (b.y() <= v && a.y() >= v)) {
            double u;
            if (std::abs(b.y() - a.y()) < 1e-12) {
              umin = std::min({umin, a.x(), b.x()});
              umax = std::max({umax, a.x(), b.x()});
              continue;
            }
            u = a.x() + (v - a.y()) * (b.x() - a.x()) / (b.y() - a.y());
            umin = std::min(umin, u);
            umax = std::max(umax, u);
          }
        }
        if (!(umin <= umax)) continue;
        const int ua = std::max(0, static_cast<int>(std::ceil(umin)));
        const int ub = std::min(k.width - 1, static_cast<int>(std::floor(umax)));
        const double nd0 = f.n.x() + f.n.z() * dv;
        const double ndu = f.n.y() / k.fx;
        for (int u = ua; u <= ub; ++u) {
          const double nd = nd0 + ndu * (u - k.cx);
          if (std::abs(nd) < 1e-12) continue;
          const double lambda = f.c / nd;
          if (lambda > kNear && lambda < depth[static_cast<std::size_t>(u)]) {
            depth[static_cast<std::size_t>(u)] = static_cast<float>(lambda);
            fid[static_cast<std::size_t>(u)] = static_cast<int>(&f - faces.data());
          }
        }
      }
      // Shade the visible surface of each pixel.
      for (int u = 0; u < k.width; ++u) {
        const auto iu = static_cast<std::size_t>(u);
        const Vector3d d(1.0, du[iu], dv);
        const int id = fid[iu];
        if (id >= 0) {
          const Face& f = faces[static_cast<std::size_t>(id)];
          const double lambda = depth[iu];
          const Vector3d p = lambda * d;
          const Vector3d q = p - f.tex_o;
          const double dn = d.norm();
          const double cos_t = std::max(0.05, std::abs(f.n.dot(d)) / dn);
          // Footprint λ‖d‖ / (fx·√cos_t) [m] decides the mip level (mip_level: same level).
          const int level = mip_level(*f.mip, lambda * dn, cos_t);
          const float tex = f.texture->sample_level(q.dot(f.tex_a), q.dot(f.tex_b), level);
          out_rgb[iu] = Vector3f(f.rgb * tex);
          out_depth[iu] = static_cast<float>(lambda);
          out_id[iu] = f.object_id;
          continue;
        }
        const Vector3d ds = r * d;
        if (ds.z() > 1e-9 && cam_pos.z() < 0.0) {
          const double lambda = -cam_pos.z() / ds.z();
          const Vector3d p = cam_pos + lambda * ds;
          const double dsn = ds.norm();
          const double cos_t = ds.z() / dsn;
          // Footprint λ‖ds‖ / (fx·√max(0.02, cos_t)) [m].
          const double a = lambda * dsn;
          const double c = std::max(0.02, cos_t);
          const double off = std::abs(p.y() - s.road_axis_y_m);
          Vector3f rgb;
          if (off <= s.road_half_width_m) {
            const bool line = off < 0.07 && std::fmod(std::abs(p.x()), 6.0) < 3.0;
            rgb = (line ? line_rgb : road_rgb) * road.sample_level(p.x(), p.y(), mip_level(road_mip, a, c));
          } else {
            rgb = pave_rgb * pavement.sample_level(p.x(), p.y(), mip_level(pave_mip, a, c));
          }
          out_rgb[iu] = Vector3f(rgb * ground_light);
          out_depth[iu] = static_cast<float>(lambda);
          out_id[iu] = kGroundId;
          continue;
        }
        const float up = static_cast<float>(std::clamp(-ds.z() / ds.norm(), 0.0, 1.0));
        out_rgb[iu] = Vector3f(Vector3f(0.62F, 0.74F, 0.95F) * (0.95F - 0.2F * up));
        out_depth[iu] = 0.0F;
        out_id[iu] = kSkyId;
      }
      emit(v, RowOut{out_rgb.data(), out_depth.data(), out_id.data()});
    }
  });
}

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

/// 4096 standard normal samples (inverse CDF at the bin centres), indexed by 12 random bits.
const std::array<float, 4096>& gauss_table() {
  static const std::array<float, 4096> table = [] {
    std::array<float, 4096> t{};
    for (int i = 0; i < 4096; ++i) {
      const double p = (i + 0.5) / 4096.0;
      // Acklam-free: bisection on erf is ample for a table built once.
      double lo = -6.0, hi = 6.0;
      for (int it = 0; it < 60; ++it) {
        const double mid = 0.5 * (lo + hi);
        if (0.5 * std::erfc(-mid / std::sqrt(2.0)) < p) lo = mid; else hi = mid;
      }
      t[static_cast<std::size_t>(i)] = static_cast<float>(0.5 * (lo + hi));
    }
    return t;
  }();
  return table;
}

/// One 8-bit view with noise (and Bayer GBRG when asked) into `img`; the truth of this view if given.
void render_8bit(const Scene& s, double t_s, const Pose3& scene_camera, std::uint64_t seed, cv::Mat& img,
                 StereoTruth* truth) {
  const StereoModel& m = s.calib.stereo_model;
  img.create(m.height, m.width, CV_8UC1);
  if (truth != nullptr) {
    truth->depth_m.create(m.height, m.width, CV_32FC1);
    truth->object_id.create(m.height, m.width, CV_32SC1);
  }
  const auto& gauss = gauss_table();
  const float sigma = static_cast<float>(m.noise_sigma);
  const bool bayer = m.bayer;
  const int width = m.width;
  // Per-row noise streams: the row seeds its stream; each draw gives five 12-bit table indices.
  render_rows(s, t_s, scene_camera, [&](int v, const RowOut& row) {
    std::uint64_t state = splitmix64(seed ^ (static_cast<std::uint64_t>(v) * 0x9E3779B97F4A7C15ULL));
    std::uint64_t bits = 0;
    int left = 0;
    std::uint8_t* out = img.ptr<std::uint8_t>(v);
    const bool even_row = (v & 1) == 0;
    for (int u = 0; u < width; ++u) {
      if (left == 0) {
        state = splitmix64(state);
        bits = state;
        left = 5;
      }
      const float n = gauss[static_cast<std::size_t>(bits & 4095U)];
      bits >>= 12;
      --left;
      const Vector3f& rgb = row.rgb[u];
      float value;
      if (bayer) {
        // GBRG: row 0 = G B, row 1 = R G.
        const bool even_col = (u & 1) == 0;
        value = even_row ? (even_col ? rgb.y() : rgb.z()) : (even_col ? rgb.x() : rgb.y());
      } else {
        value = 0.299F * rgb.x() + 0.587F * rgb.y() + 0.114F * rgb.z();
      }
      const float g = value * 235.0F + sigma * n;
      out[u] = static_cast<std::uint8_t>(std::clamp(g + 0.5F, 0.0F, 255.0F));
    }
    if (truth != nullptr) {
      std::copy(row.depth, row.depth + width, truth->depth_m.ptr<float>(v));
      std::copy(row.id, row.id + width, truth->object_id.ptr<std::int32_t>(v));
    }
  });
}

}  // namespace

void render_view(const Scene& s, double t_s, const Pose3& scene_camera, cv::Mat& rgb, StereoTruth* truth) {
  const StereoModel& m = s.calib.stereo_model;
  rgb.create(m.height, m.width, CV_32FC3);
  if (truth != nullptr) {
    truth->depth_m.create(m.height, m.width, CV_32FC1);
    truth->object_id.create(m.height, m.width, CV_32SC1);
  }
  const int width = m.width;
  render_rows(s, t_s, scene_camera, [&](int v, const RowOut& row) {
    auto* out = rgb.ptr<cv::Vec3f>(v);
    for (int u = 0; u < width; ++u) out[u] = cv::Vec3f(row.rgb[u].x(), row.rgb[u].y(), row.rgb[u].z());
    if (truth != nullptr) {
      std::copy(row.depth, row.depth + width, truth->depth_m.ptr<float>(v));
      std::copy(row.id, row.id + width, truth->object_id.ptr<std::int32_t>(v));
    }
  });
}

StereoPair render_stereo(const Scene& s, Timestamp t, Rng& rng) {
  StereoPair pair;
  render_stereo(s, t, rng, pair, nullptr);
  return pair;
}

void render_stereo(const Scene& s, Timestamp t, Rng& rng, StereoPair& out, StereoTruth* truth) {
  const double t_s = scene_time_s(s, t);
  const Pose3 left = left_camera_in_scene(s, t);
  const Pose3 right = left * pose_from_xyzrpy(0.0, s.calib.stereo_model.baseline_m, 0.0, 0.0, 0.0, 0.0);
  const std::uint64_t seed_left = rng();
  const std::uint64_t seed_right = rng();
  render_8bit(s, t_s, left, seed_left, out.left, truth);
  render_8bit(s, t_s, right, seed_right, out.right, nullptr);
  out.stamp = t;
  out.format = s.calib.stereo_model.bayer ? PixelFormat::kBayerGB8 : PixelFormat::kMono8;
  out.exposure_us = 0;
  out.pair_skew_us = 0;
}

drivers::robotcar::CameraModel left_camera_model(const Scene& s) {
  const StereoModel& m = s.calib.stereo_model;
  return drivers::robotcar::CameraModel{m.fx_px, m.fy_px, m.cx_px, m.cy_px, drivers::robotcar::xb3_G_camera_image(0.0)};
}

drivers::robotcar::CameraModel right_camera_model(const Scene& s) {
  const StereoModel& m = s.calib.stereo_model;
  return drivers::robotcar::CameraModel{m.fx_px, m.fy_px, m.cx_px, m.cy_px,
                                        drivers::robotcar::xb3_G_camera_image(m.baseline_m)};
}

}  // namespace evigrid::sim
