// The evidential stereo sensor model (see stereo_model.hpp for the geometry and the equations).
#include "evigrid/stereo_model.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>

#include "evigrid/ldmrs_geometry.hpp"
#include "evigrid/stereo_disparity.hpp"

namespace evigrid {

namespace {
/// Zeroes a matrix in place. (cv::Mat::setTo allocates a small buffer per call; this does not.)
void zero(cv::Mat& m) {
  const std::size_t row_bytes = static_cast<std::size_t>(m.cols) * m.elemSize();
  for (int r = 0; r < m.rows; ++r) std::memset(m.ptr(r), 0, row_bytes);
}
}  // namespace

GroundLine ground_line_from_mounting(const ScaledCamera& cam, double height_m, double pitch_rad) {
  GroundLine g;
  const double k = cam.baseline_m / height_m;
  g.slope = k * std::cos(pitch_rad);
  g.intercept = k * (cam.f_px * std::sin(pitch_rad) - cam.cy_px * std::cos(pitch_rad));
  g.height_m = height_m;
  g.pitch_rad = pitch_rad;
  g.inlier_rows = 0;
  g.source = GroundSource::kNominal;
  return g;
}

bool mounting_from_line(const ScaledCamera& cam, double slope, double intercept, double& height_m,
                        double& pitch_rad) {
  if (!(slope > 0.0) || !std::isfinite(intercept)) return false;
  const double v_horizon = -intercept / slope;
  pitch_rad = std::atan((cam.cy_px - v_horizon) / cam.f_px);
  height_m = cam.baseline_m * std::cos(pitch_rad) / slope;
  return std::isfinite(height_m) && height_m > 0.0;
}

int compute_v_disparity(const cv::Mat& disparity16, int num_disparities, cv::Mat& vdisp) {
  vdisp.create(disparity16.rows, num_disparities, CV_32SC1);
  zero(vdisp);
  int valid = 0;
  for (int v = 0; v < disparity16.rows; ++v) {
    const auto* row = disparity16.ptr<std::int16_t>(v);
    auto* hist = vdisp.ptr<std::int32_t>(v);
    for (int u = 0; u < disparity16.cols; ++u) {
      const std::int16_t raw = row[u];
      if (!disparity_valid(raw)) continue;
      ++valid;
      const int bin = (raw + kDisparityScale / 2) / kDisparityScale;
      if (bin < num_disparities) ++hist[bin];
    }
  }
  return valid;
}

namespace {

struct Candidate {
  std::int16_t v;
  std::int16_t d;
};

/// Pixels of row v within ±tol of disparity dl (integer bins), and whether dl is matchable at all.
int row_support(const cv::Mat& vdisp, int v, double dl, double tol) {
  const int lo = std::max(1, static_cast<int>(std::ceil(dl - tol)));
  const int hi = std::min(vdisp.cols - 1, static_cast<int>(std::floor(dl + tol)));
  const auto* hist = vdisp.ptr<std::int32_t>(v);
  int s = 0;
  for (int d = lo; d <= hi; ++d) s += hist[d];
  return s;
}

bool plausible(const ScaledCamera& cam, const StereoCamera& nominal, const StereoModelParams& p, double slope,
               double intercept, double& h, double& pitch) {
  if (!mounting_from_line(cam, slope, intercept, h, pitch)) return false;
  return std::abs(h - nominal.nominal_height_m) <= p.max_height_dev_m &&
         std::abs(pitch - nominal.nominal_pitch_rad) <= p.max_pitch_dev_rad;
}

struct LineScore {
  long long pixels = 0;
  int rows = 0;           // rows whose support reaches vdisp_min_count
  int matchable_rows = 0;  // rows where the line's disparity is in [1, num_disparities − 1]
};

LineScore score_line(const cv::Mat& vdisp, double slope, double intercept, const StereoModelParams& p,
                     int row_begin, int row_end) {
  LineScore s;
  const double dmax = vdisp.cols - 1;
  for (int v = row_begin; v < row_end; ++v) {
    const double dl = slope * v + intercept;
    if (dl < 1.0 || dl > dmax) continue;
    ++s.matchable_rows;
    const int support = row_support(vdisp, v, dl, p.ransac_tolerance_px);
    if (support >= p.vdisp_min_count) {
      s.pixels += support;
      ++s.rows;
    }
  }
  return s;
}

/// Count-weighted least squares d = a·v + c over the cells within tolerance of the current line.
bool refine_line(const cv::Mat& vdisp, const StereoModelParams& p, int row_begin, int row_end, double& slope,
                 double& intercept) {
  double sw = 0, sv = 0, sd = 0, svv = 0, svd = 0;
  const double dmax = vdisp.cols - 1;
  for (int v = row_begin; v < row_end; ++v) {
    const double dl = slope * v + intercept;
    if (dl < 1.0 || dl > dmax) continue;
    const int lo = std::max(1, static_cast<int>(std::ceil(dl - p.ransac_tolerance_px)));
    const int hi = std::min(vdisp.cols - 1, static_cast<int>(std::floor(dl + p.ransac_tolerance_px)));
    const auto* hist = vdisp.ptr<std::int32_t>(v);
    for (int d = lo; d <= hi; ++d) {
      const double w = hist[d];
      sw += w;
      sv += w * v;
      sd += w * d;
      svv += w * v * v;
      svd += w * v * d;
    }
  }
  const double den = sw * svv - sv * sv;
  if (sw <= 0.0 || std::abs(den) < 1e-9) return false;
  slope = (sw * svd - sv * sd) / den;
  intercept = (sd - slope * sv) / sw;
  return true;
}

}  // namespace

GroundLine fit_ground_line(const cv::Mat& vdisp, const ScaledCamera& cam, const StereoCamera& nominal,
                           const StereoModelParams& params, int row_begin, int row_end) {
  const GroundLine fallback = ground_line_from_mounting(cam, nominal.nominal_height_m, nominal.nominal_pitch_rad);
  row_begin = std::clamp(row_begin, 0, vdisp.rows);
  row_end = std::clamp(row_end, row_begin, vdisp.rows);

  // Hypothesis seeds: per row, the two fullest disparity bins (d ≥ 1) with enough pixels. Fixed
  // capacity on the stack: no allocation per frame.
  constexpr int kMaxCandidates = 4096;
  std::array<Candidate, kMaxCandidates> cand{};
  int n = 0;
  for (int v = row_begin; v < row_end && n + 2 <= kMaxCandidates; ++v) {
    const auto* hist = vdisp.ptr<std::int32_t>(v);
    int best = -1, second = -1;
    for (int d = 1; d < vdisp.cols; ++d) {
      if (hist[d] < params.vdisp_min_count) continue;
      if (best < 0 || hist[d] > hist[best]) {
        second = best;
        best = d;
      } else if (second < 0 || hist[d] > hist[second]) {
        second = d;
      }
    }
    if (best >= 0) cand[static_cast<std::size_t>(n++)] = {static_cast<std::int16_t>(v), static_cast<std::int16_t>(best)};
    if (second >= 0) cand[static_cast<std::size_t>(n++)] = {static_cast<std::int16_t>(v), static_cast<std::int16_t>(second)};
  }
  if (n < 2) return fallback;

  std::mt19937 rng(params.ransac_seed);
  double best_slope = 0, best_intercept = 0;
  long long best_pixels = -1;
  for (int it = 0; it < params.ransac_iterations; ++it) {
    const Candidate a = cand[rng() % static_cast<unsigned>(n)];
    const Candidate b = cand[rng() % static_cast<unsigned>(n)];
    if (std::abs(a.v - b.v) < 8) continue;  // too close to give a slope
    const double slope = static_cast<double>(b.d - a.d) / static_cast<double>(b.v - a.v);
    const double intercept = a.d - slope * a.v;
    double h = 0, pitch = 0;
    if (!plausible(cam, nominal, params, slope, intercept, h, pitch)) continue;
    const LineScore s = score_line(vdisp, slope, intercept, params, row_begin, row_end);
    if (s.pixels > best_pixels) {
      best_pixels = s.pixels;
      best_slope = slope;
      best_intercept = intercept;
    }
  }
  if (best_pixels <= 0) return fallback;

  // Refinement is unconstrained: when the road's own line lies outside the plausibility window,
  // the best constrained hypothesis sits on the window's edge and the least-squares fit of its
  // inliers walks out of it. That is "no plausible ground", not a ground to clamp: fall back.
  double slope = best_slope, intercept = best_intercept;
  for (int pass = 0; pass < 3; ++pass) {
    if (!refine_line(vdisp, params, row_begin, row_end, slope, intercept)) break;
    double h = 0, pitch = 0;
    if (!plausible(cam, nominal, params, slope, intercept, h, pitch)) return fallback;
  }
  GroundLine g;
  if (!plausible(cam, nominal, params, slope, intercept, g.height_m, g.pitch_rad)) return fallback;
  const LineScore s = score_line(vdisp, slope, intercept, params, row_begin, row_end);
  if (s.matchable_rows < 10 || s.rows < params.min_inlier_frac * s.matchable_rows) return fallback;
  g.slope = slope;
  g.intercept = intercept;
  g.inlier_rows = s.rows;
  g.source = GroundSource::kFitted;
  return g;
}

namespace {
/// Evidence of a landing or a cell (peak_spread) and a see-through discounted one kept below 1,
/// so that the count atanh(v)/α_a that gives it stays finite.
constexpr double kMaxEvidence = 0.999999;
}  // namespace

int classify_and_u_disparity(const cv::Mat& disparity16, const GroundLine& ground, const StereoModelParams& params,
                             int num_disparities, int row_begin, int row_end, cv::Mat& ground_mask,
                             cv::Mat& obstacle_mask, cv::Mat& ucount, cv::Mat& usum, cv::Mat* uband,
                             double f_times_b, std::span<std::int32_t> uslice) {
  ground_mask.create(disparity16.size(), CV_8UC1);
  if (uband != nullptr) {
    uband->create(num_disparities, disparity16.cols, CV_32SC1);
    zero(*uband);
  }
  const LaserBand& band = params.laser_band;
  const bool split = uband != nullptr && band.enabled && f_times_b > 0.0;
  obstacle_mask.create(disparity16.size(), CV_8UC1);
  ucount.create(num_disparities, disparity16.cols, CV_32SC1);
  usum.create(num_disparities, disparity16.cols, CV_32FC1);
  zero(ground_mask);
  zero(obstacle_mask);
  zero(ucount);
  zero(usum);
  row_begin = std::clamp(row_begin, 0, disparity16.rows);
  row_end = std::clamp(row_end, row_begin, disparity16.rows);
  const int slices = params.see_through_slices;
  const bool sliced = slices > 0 && uslice.size() == static_cast<std::size_t>(num_disparities) *
                                                        static_cast<std::size_t>(disparity16.cols) *
                                                        static_cast<std::size_t>(slices);
  if (sliced) std::fill(uslice.begin(), uslice.end(), 0);

  const auto h = static_cast<float>(ground.height_m);
  const auto min_h = static_cast<float>(params.min_height_m);
  const auto max_h = static_cast<float>(params.max_height_m);
  const DisparityBins bins = u_disparity_bins(params, num_disparities);
  const auto dmin = static_cast<float>(bins.lo);
  const auto dmax = static_cast<float>(bins.hi);
  constexpr float kInvScale = 1.0F / kDisparityScale;
  const float slices_per_m = sliced ? static_cast<float>(slices) / (max_h - min_h) : 0.0F;
  int obstacles = 0;
  for (int v = row_begin; v < row_end; ++v) {
    const auto dg = static_cast<float>(ground.disparity_at(v));
    const auto* row = disparity16.ptr<std::int16_t>(v);
    auto* gm = ground_mask.ptr<std::uint8_t>(v);
    auto* om = obstacle_mask.ptr<std::uint8_t>(v);
    for (int u = 0; u < disparity16.cols; ++u) {
      const std::int16_t raw = row[u];
      if (!disparity_valid(raw)) continue;  // invalid: neither ground nor obstacle, never a range
      const float d = static_cast<float>(raw) * kInvScale;
      const float height = h * (d - dg) / d;  // H = h·(d − d_g(v))/d above the ground plane
      if (std::abs(height) < min_h) {
        gm[u] = 255;
      } else if (height >= min_h && height <= max_h) {
        om[u] = 255;
        ++obstacles;
        if (d >= dmin && d <= dmax) {
          const int bin = static_cast<int>(d + 0.5F);
          ++ucount.ptr<std::int32_t>(bin)[u];
          usum.ptr<float>(bin)[u] += d;
          if (sliced) {
            const int k = std::clamp(static_cast<int>((height - min_h) * slices_per_m), 0, slices - 1);
            ++uslice[(static_cast<std::size_t>(bin) * static_cast<std::size_t>(disparity16.cols) +
                      static_cast<std::size_t>(u)) * static_cast<std::size_t>(slices) + static_cast<std::size_t>(k)];
          }
          if (uband != nullptr) {
            const double range = split ? f_times_b / d : 0.0;
            const bool seen_by_laser = !split || band.contains(height, range) ||
                                       (!params.hidden_below_band && band.below(height, range));
            if (seen_by_laser) ++uband->ptr<std::int32_t>(bin)[u];
          }
        }
      }
    }
  }
  return obstacles;
}

ProjectedCell project_gd(const ScaledCamera& cam, double u, double d) {
  ProjectedCell p;
  const double fb = cam.f_px * cam.baseline_m;
  const double du = u - cam.cx_px;
  p.forward_m = fb / d;
  p.lateral_m = du * cam.baseline_m / d;
  p.j[0][0] = 0.0;                                // ∂forward/∂u
  p.j[0][1] = -fb / (d * d);                      // ∂forward/∂d
  p.j[1][0] = cam.baseline_m / d;                 // ∂lateral/∂u
  p.j[1][1] = -du * cam.baseline_m / (d * d);     // ∂lateral/∂d
  return p;
}

namespace {
/// The runs of column u over bins [dmin, dmax] (udisp_merge_px): adjacent non-empty bins whose
/// consecutive mean disparities lie closer than merge_px; f(first bin, last bin, pixels, sum of
/// their disparities) for each, in ascending bins.
template <class F>
void for_each_merged_run(const cv::Mat& ucount, const cv::Mat& usum, double merge_px, int dmin, int dmax, int u, F&& f) {
  int bin = dmin;
  while (bin <= dmax) {
    if (ucount.ptr<std::int32_t>(bin)[u] == 0) {
      ++bin;
      continue;
    }
    std::int32_t n = 0;
    double dsum = 0.0, last_mean = 0.0;
    int b = bin;
    for (; b <= dmax; ++b) {
      const std::int32_t c = ucount.ptr<std::int32_t>(b)[u];
      if (c == 0) break;
      const double sum = static_cast<double>(usum.ptr<float>(b)[u]);
      const double mean = sum / c;
      if (n > 0 && !(mean - last_mean < merge_px)) break;
      n += c;
      dsum += sum;
      last_mean = mean;
    }
    f(bin, b - 1, n, dsum);
    bin = b;
  }
}
}  // namespace

void u_disparity_run_counts(const cv::Mat& ucount, const cv::Mat& usum, const StereoModelParams& params,
                            cv::Mat& counts) {
  ucount.copyTo(counts);
  if (!(params.udisp_merge_px > 0.0) || usum.size() != ucount.size()) return;
  const DisparityBins bins = u_disparity_bins(params, ucount.rows);
  const int dmin = bins.lo;
  const int dmax = bins.hi;
  for (int u = 0; u < ucount.cols; ++u) {
    for_each_merged_run(ucount, usum, params.udisp_merge_px, dmin, dmax, u, [&](int b0, int b1, std::int32_t n, double) {
      for (int b = b0; b <= b1; ++b) counts.ptr<std::int32_t>(b)[u] = n;
    });
  }
}

int project_u_disparity(const cv::Mat& ucount, const cv::Mat& usum, const ScaledCamera& cam,
                        const Pose3& camera_to_vehicle, const StereoModelParams& params,
                        const GridGeometry& geometry, std::span<float> c_total, const cv::Mat* uband,
                        std::span<float> c_band, std::span<const std::int32_t> uslice, std::span<float> c_slice) {
  if (c_total.size() != geometry.cells()) return 0;
  const bool banded = uband != nullptr && c_band.size() == c_total.size() && uband->size() == ucount.size();
  const auto slices = static_cast<std::size_t>(std::max(params.see_through_slices, 0));
  const bool sliced = slices > 0 && c_slice.size() == slices * c_total.size() &&
                      uslice.size() == static_cast<std::size_t>(ucount.rows) * static_cast<std::size_t>(ucount.cols) * slices;
  if (sliced) std::fill(c_slice.begin(), c_slice.end(), 0.0F);
  const bool peak = params.peak_spread;
  const Eigen::Matrix2d r2 = camera_to_vehicle.linear().topLeftCorner<2, 2>();
  const double su2 = params.sigma_u_px * params.sigma_u_px;
  const double sd2 = params.sigma_d_px * params.sigma_d_px;
  const int hf = std::clamp(params.window_forward_cells / 2, 0, 31);  // the window fits w[]
  const int hl = std::clamp(params.window_lateral_cells / 2, 0, 31);
  const double res = geometry.resolution_m;
  constexpr int kMaxWindow = 64 * 64;
  std::array<double, kMaxWindow> w{};
  const DisparityBins bins = u_disparity_bins(params, ucount.rows);
  const int dmin = bins.lo;
  const int dmax = bins.hi;
  // One U-disparity cell (or a run of merged ones): n obstacle pixels at mean disparity d, of
  // which in_band_n in the laser band, slice_counts[k] in height slice k. False when it projects
  // nowhere (beyond max_range_m, a degenerate covariance, an empty window).
  const auto project_one = [&](int u, double d, std::int32_t n, std::int32_t in_band_n,
                               const std::int32_t* slice_counts) -> bool {
    const ProjectedCell pc = project_gd(cam, u, d);
    if (pc.forward_m > params.max_range_m) return false;
    // μ = G_D(U_i), then into the vehicle frame (z = 0 in the camera frame).
    const Eigen::Vector3d mu = camera_to_vehicle * Eigen::Vector3d(pc.forward_m, pc.lateral_m, 0.0);
    // K = J·diag(σu², σd²)·Jᵀ, J rotated into the vehicle frame with the camera's yaw part.
    Eigen::Matrix2d j;
    j << pc.j[0][0], pc.j[0][1], pc.j[1][0], pc.j[1][1];
    j = r2 * j;
    const Eigen::Matrix2d k = j * Eigen::Vector2d(su2, sd2).asDiagonal() * j.transpose();
    const double det = k.determinant();
    if (!(det > 1e-12)) return false;
    const Eigen::Matrix2d kinv = k.inverse();
    const std::int64_t cx = GridGeometry::axis_cell(mu.x(), geometry.origin_x_m, res);
    const std::int64_t cy = GridGeometry::axis_cell(mu.y(), geometry.origin_y_m, res);
    // f(U_i, c_k) ∝ exp(−½·‖c_k − μ‖²_K) over the window, normalised to sum 1.
    double total = 0.0;
    int idx = 0;
    for (int dx = -hf; dx <= hf; ++dx) {
      for (int dy = -hl; dy <= hl; ++dy, ++idx) {
        const double ex = geometry.origin_x_m + (static_cast<double>(cx + dx) + 0.5) * res - mu.x();
        const double ey = geometry.origin_y_m + (static_cast<double>(cy + dy) + 0.5) * res - mu.y();
        const double m2 = ex * (kinv(0, 0) * ex + kinv(0, 1) * ey) + ey * (kinv(1, 0) * ex + kinv(1, 1) * ey);
        w[static_cast<std::size_t>(idx)] = std::exp(-0.5 * m2);
        total += w[static_cast<std::size_t>(idx)];
      }
    }
    if (!(total > 0.0)) return false;
    // The seed: I_obst(U_i) (the bin's pixels) spread with weights summing to 1. peak_spread:
    // tanh(α_a·pixels) at the peak weight, in proportion elsewhere, as −ln(1 − v) so that the
    // landings in a cell add up as independent evidence.
    double scale = static_cast<double>(n) / total;
    if (peak) {
      double w_peak = 0.0;
      for (int q = 0; q < idx; ++q) w_peak = std::max(w_peak, w[static_cast<std::size_t>(q)]);
      scale = std::tanh(params.alpha_a * n) / w_peak;
    }
    // In-band share: the seed's path as it always was (in-band pixels over the window's weights).
    const double band_scale = !banded ? 0.0
                              : peak    ? static_cast<double>(in_band_n) / n
                                        : static_cast<double>(in_band_n) / total;
    idx = 0;
    for (int dx = -hf; dx <= hf; ++dx) {
      for (int dy = -hl; dy <= hl; ++dy, ++idx) {
        const std::int64_t ix = cx + dx, iy = cy + dy;
        if (ix < 0 || iy < 0 || ix >= geometry.width || iy >= geometry.height) continue;
        const std::size_t cell = static_cast<std::size_t>(iy) * static_cast<std::size_t>(geometry.width) +
                                 static_cast<std::size_t>(ix);
        const double e = w[static_cast<std::size_t>(idx)] * scale;
        const double add = peak ? -std::log1p(-std::min(e, kMaxEvidence)) : e;
        c_total[cell] += static_cast<float>(add);
        if (banded) {
          c_band[cell] += static_cast<float>((peak ? add : w[static_cast<std::size_t>(idx)]) * band_scale);
        }
        if (slice_counts != nullptr) {
          for (std::size_t sl = 0; sl < slices; ++sl) {
            if (slice_counts[sl] > 0) {
              c_slice[sl * c_total.size() + cell] += static_cast<float>(e * slice_counts[sl] / n);
            }
          }
        }
      }
    }
    return true;
  };
  const auto slice_ptr = [&](int bin, int u) {
    return sliced ? &uslice[(static_cast<std::size_t>(bin) * static_cast<std::size_t>(ucount.cols) +
                             static_cast<std::size_t>(u)) * slices]
                  : nullptr;
  };
  int projected = 0;
  if (!(params.udisp_merge_px > 0.0)) {
    // The seed's: every (d, u) cell on its own.
    for (int bin = dmin; bin <= dmax; ++bin) {
      const auto* cnt = ucount.ptr<std::int32_t>(bin);
      const auto* sum = usum.ptr<float>(bin);
      const auto* in_band = banded ? uband->ptr<std::int32_t>(bin) : nullptr;
      for (int u = 0; u < ucount.cols; ++u) {
        if (cnt[u] < params.udisp_min_count) continue;
        const double d = static_cast<double>(sum[u]) / cnt[u];  // mean sub-pixel disparity
        if (project_one(u, d, cnt[u], banded ? in_band[u] : 0, slice_ptr(bin, u))) ++projected;
      }
    }
  } else {
    // Runs of adjacent bins of a column whose mean disparities lie closer than udisp_merge_px are
    // one surface whose pixels the integer bins split: one cell at their joint mean.
    std::array<std::int32_t, kMaxSeeThroughSlices> run_slices{};
    if (slices > run_slices.size()) return 0;  // more slices than the config allows
    for (int u = 0; u < ucount.cols; ++u) {
      for_each_merged_run(ucount, usum, params.udisp_merge_px, dmin, dmax, u, [&](int b0, int b1, std::int32_t n, double dsum) {
        if (n < params.udisp_min_count) return;
        std::int32_t in_band_n = 0;
        if (sliced) std::fill_n(run_slices.begin(), slices, 0);
        for (int b = b0; b <= b1; ++b) {
          if (banded) in_band_n += uband->ptr<std::int32_t>(b)[u];
          if (sliced) {
            const std::int32_t* sc = slice_ptr(b, u);
            for (std::size_t k = 0; k < slices; ++k) run_slices[k] += sc[k];
          }
        }
        if (project_one(u, dsum / n, n, in_band_n, sliced ? run_slices.data() : nullptr)) ++projected;
      });
    }
  }
  if (peak) {
    // −ln Π(1 − v) back to the count the seed's tanh turns into 1 − Π(1 − v).
    for (std::size_t i = 0; i < c_total.size(); ++i) {
      const float l = c_total[i];
      if (!(l > 0.0F)) continue;
      const double v = std::min(-std::expm1(-static_cast<double>(l)), kMaxEvidence);
      const auto c = static_cast<float>(std::atanh(v) / params.alpha_a);
      if (banded) c_band[i] = c_band[i] / l * c;
      c_total[i] = c;
    }
  }
  return projected;
}

DisparityBins u_disparity_bins(const StereoModelParams& p, int num_disparities) {
  DisparityBins b;
  b.lo = std::max(1, p.udisp_min_disparity);
  b.hi = num_disparities > 0 ? std::min(p.udisp_max_disparity, num_disparities - 1) : p.udisp_max_disparity;
  return b;
}

DepthRange u_disparity_depth_range(const ScaledCamera& cam, const StereoModelParams& p, int num_disparities) {
  const double fb = cam.f_px * cam.baseline_m;
  const DisparityBins bins = u_disparity_bins(p, num_disparities);
  return {fb / std::max(1, bins.hi), std::min(fb / bins.lo, p.max_range_m)};
}

namespace {

/// The points every half cell (of the grid) along each image column's ray, within the
/// U-disparity range: where stereo_free_space() and stereo_see_through() count the rows.
struct RaySamples {
  double fb = 0.0, near_m = 0.0, step = 0.0;
  int samples = 0;

  /// The samples whose disparity f·b/z lies in [d_lo, d_hi]: [k0, k1]; false when there are none.
  bool range(double d_lo, double d_hi, int& k0, int& k1) const {
    // D in [d_lo, d_hi] ⇔ z = f·b/D in [f·b/d_hi, f·b/d_lo].
    if (!(d_hi >= d_lo) || !(d_hi > 0.0)) return false;
    const double z_lo = fb / d_hi;
    k0 = std::max(0, static_cast<int>(std::ceil((z_lo - near_m) / step)));
    k1 = last_at_or_before(d_lo);
    return k0 <= k1;
  }
  /// The last sample at or before depth f·b/d (d ≤ 0: the last one); negative before the first.
  [[nodiscard]] int last_at_or_before(double d) const {
    const double z = d > 0.0 ? fb / d : std::numeric_limits<double>::infinity();
    const double k = std::floor((z - near_m) / step);
    return k >= samples - 1 ? samples - 1 : static_cast<int>(k);
  }
  [[nodiscard]] double depth(int k) const { return near_m + k * step; }
};

/// No samples (samples = 0) when the U-disparity range is empty.
RaySamples ray_samples(const ScaledCamera& cam, const StereoModelParams& params, const GridGeometry& geometry) {
  RaySamples r;
  r.fb = cam.f_px * cam.baseline_m;
  const auto [near_m, far_m] = u_disparity_depth_range(cam, params);
  r.near_m = near_m;
  r.step = 0.5 * geometry.resolution_m;
  if (far_m >= near_m) r.samples = static_cast<int>(std::floor((far_m - near_m) / r.step)) + 1;
  return r;
}

/// The rows [row_begin, row_end) clamped to the image and its columns' ray samples; false when
/// there is no row or no sample to count.
bool rows_and_rays(const cv::Mat& disparity16, const ScaledCamera& cam, const StereoModelParams& params,
                   const GridGeometry& geometry, int& row_begin, int& row_end, RaySamples& rays) {
  row_begin = std::clamp(row_begin, 0, disparity16.rows);
  row_end = std::clamp(row_end, row_begin, disparity16.rows);
  rays = ray_samples(cam, params, geometry);
  return rays.samples > 0 && row_end > row_begin;
}

/// The grid cell (index) of column u's ray at depth z, or -1 outside the grid.
std::int64_t ray_cell(const ScaledCamera& cam, const Pose3& camera_to_vehicle, const GridGeometry& geometry, int u,
                      double z) {
  const double ray_y = (u - cam.cx_px) / cam.f_px;
  const Eigen::Vector3d p = camera_to_vehicle * Eigen::Vector3d(z, ray_y * z, 0.0);
  const std::int64_t ix = GridGeometry::axis_cell(p.x(), geometry.origin_x_m, geometry.resolution_m);
  const std::int64_t iy = GridGeometry::axis_cell(p.y(), geometry.origin_y_m, geometry.resolution_m);
  if (ix < 0 || iy < 0 || ix >= geometry.width || iy >= geometry.height) return -1;
  return iy * geometry.width + ix;
}

/// Narrows [lo, hi] to the D with k·D ≤ g (at_most) or k·D ≥ g (!at_most); empties it (hi < 0)
/// when no D qualifies.
void bound_disparity(double k, double g, bool at_most, double& lo, double& hi) {
  if (k == 0.0) {
    if (at_most ? !(0.0 <= g) : !(0.0 >= g)) hi = -1.0;  // never (or always: nothing to narrow)
    return;
  }
  const double x = g / k;
  // k·D ≤ g: D ≤ g/k for k > 0, D ≥ g/k for k < 0 (and the reverse for ≥).
  if ((k > 0.0) == at_most) {
    hi = std::min(hi, x);
  } else {
    lo = std::max(lo, x);
  }
}
}  // namespace

int stereo_free_space(const cv::Mat& disparity16, const GroundLine& ground, const cv::Mat& ucount,
                      const ScaledCamera& cam, const Pose3& camera_to_vehicle, const StereoModelParams& params,
                      const GridGeometry& geometry, int row_begin, int row_end, cv::Mat& columns,
                      std::span<float> free_mass) {
  std::fill(free_mass.begin(), free_mass.end(), 0.0F);
  if (free_mass.size() != geometry.cells() || disparity16.empty() || !(ground.height_m > 0.0)) return 0;
  // Samples along every column's ray: z_k = near + k·step, half a cell apart.
  RaySamples rays;
  if (!rows_and_rays(disparity16, cam, params, geometry, row_begin, row_end, rays)) return 0;
  const int width = disparity16.cols;
  const double fb = rays.fb;
  const int samples = rays.samples;
  // Row v at sample k counts as crossed when the point lies between min_height_m and max_height_m
  // above the ground on v's ray (d_g(v) ≥ D·(1 − max/h) and d_g(v) ≤ D·(1 − min/h)) and v's pixel
  // lies beyond it (d ≤ D − margin). Each condition bounds D on one side, so the samples where a
  // row counts form an interval of k: per column, +1 at its first sample and −1 after its last
  // (a difference array), crossed(k) and measured(k) by a running sum. O(pixels + samples).
  const int stride = samples + 1;
  columns.create(width, 2 * stride, CV_32SC1);
  zero(columns);
  const double h = ground.height_m;
  const double k_top = 1.0 - params.max_height_m / h;
  const double k_bottom = 1.0 - params.min_height_m / h;
  constexpr float kInvScale = 1.0F / kDisparityScale;
  for (int v = row_begin; v < row_end; ++v) {
    const double dg = ground.disparity_at(v);
    double w_lo = 0.0;
    double w_hi = std::numeric_limits<double>::infinity();
    bound_disparity(k_top, dg, true, w_lo, w_hi);      // D·k_top ≤ d_g(v)
    bound_disparity(k_bottom, dg, false, w_lo, w_hi);  // D·k_bottom ≥ d_g(v)
    int m0 = 0, m1 = -1;
    const bool in_band = rays.range(w_lo, w_hi, m0, m1);
    if (!in_band) continue;
    const auto* row = disparity16.ptr<std::int16_t>(v);
    for (int u = 0; u < width; ++u) {
      const std::int16_t raw = row[u];
      if (!disparity_valid(raw)) continue;  // no disparity: neither measured nor crossed
      auto* crossed = columns.ptr<std::int32_t>(u);
      auto* measured = crossed + stride;
      ++measured[m0];
      --measured[m1 + 1];
      const double d = static_cast<double>(raw) * kInvScale;
      int c0 = 0, c1 = -1;
      if (rays.range(std::max(w_lo, d + params.free_margin_px), w_hi, c0, c1)) {
        ++crossed[c0];
        --crossed[c1 + 1];
      }
    }
  }
  const auto conf = static_cast<float>(params.free_confidence);
  for (int u = 0; u < width; ++u) {
    const auto* crossed_diff = columns.ptr<std::int32_t>(u);
    const auto* measured_diff = crossed_diff + stride;
    int crossed = 0;
    int measured = 0;
    for (int k = 0; k < samples; ++k) {
      crossed += crossed_diff[k];
      measured += measured_diff[k];
      if (crossed < params.free_min_rays) continue;  // a crossed row is a measured one: measured ≥ crossed
      const double z = rays.depth(k);
      const double disparity = fb / z;
      const int bin = static_cast<int>(disparity + 0.5);
      if (bin < ucount.rows && ucount.ptr<std::int32_t>(bin)[u] >= params.udisp_min_count) continue;
      const double share = static_cast<double>(crossed) / measured;
      const std::int64_t cell = ray_cell(cam, camera_to_vehicle, geometry, u, z);
      if (cell < 0) continue;
      float& m = free_mass[static_cast<std::size_t>(cell)];
      m = std::max(m, conf * static_cast<float>(share));
    }
  }
  return static_cast<int>(std::count_if(free_mass.begin(), free_mass.end(), [](float m) { return m > 0.0F; }));
}

int stereo_see_through(const cv::Mat& disparity16, const GroundLine& ground, const ScaledCamera& cam,
                       const Pose3& camera_to_vehicle, const StereoModelParams& params,
                       const GridGeometry& geometry, int row_begin, int row_end, std::vector<std::int32_t>& columns,
                       std::span<float> share) {
  const int slices = params.see_through_slices;
  const std::size_t cells = geometry.cells();
  std::fill(share.begin(), share.end(), 0.0F);
  if (slices <= 0 || share.size() != static_cast<std::size_t>(slices) * cells || disparity16.empty() ||
      !(ground.height_m > 0.0)) {
    return 0;
  }
  RaySamples rays;
  if (!rows_and_rays(disparity16, cam, params, geometry, row_begin, row_end, rays)) return 0;
  const int width = disparity16.cols;
  const double fb = rays.fb;
  const int samples = rays.samples;
  const auto stride = static_cast<std::size_t>(samples) + 1;
  // Per column and slice two difference arrays (crossed, measured) over the samples.
  const std::size_t per_column = static_cast<std::size_t>(slices) * 2 * stride;
  columns.assign(static_cast<std::size_t>(width) * per_column, 0);
  const double h = ground.height_m;
  const double slice_m = (params.max_height_m - params.min_height_m) / slices;
  constexpr float kInvScale = 1.0F / kDisparityScale;
  // Per row, each slice's interval of samples (where the row's ray is at a height in the slice)
  // is the same in every column; per pixel, the last sample its ray passes is one index.
  struct SliceRange {
    double w_lo = 0.0, w_hi = 0.0;
    int m0 = 0, m1 = -1;
    bool any = false;
  };
  std::array<SliceRange, kMaxSeeThroughSlices> ranges{};
  const int used = std::min(slices, kMaxSeeThroughSlices);
  for (int v = row_begin; v < row_end; ++v) {
    const double dg = ground.disparity_at(v);
    bool any = false;
    for (int k = 0; k < used; ++k) {
      // Row v's ray is at a height in slice k where d_g(v) lies between D·(1 − top/h) and
      // D·(1 − bottom/h): an interval of D, so of samples.
      SliceRange& r = ranges[static_cast<std::size_t>(k)];
      const double bottom = params.min_height_m + k * slice_m;
      r.w_lo = 0.0;
      r.w_hi = std::numeric_limits<double>::infinity();
      bound_disparity(1.0 - (bottom + slice_m) / h, dg, true, r.w_lo, r.w_hi);
      bound_disparity(1.0 - bottom / h, dg, false, r.w_lo, r.w_hi);
      r.any = rays.range(r.w_lo, r.w_hi, r.m0, r.m1);
      any = any || r.any;
    }
    if (!any) continue;
    const auto* row = disparity16.ptr<std::int16_t>(v);
    for (int u = 0; u < width; ++u) {
      const std::int16_t raw = row[u];
      if (!disparity_valid(raw)) continue;  // no disparity: neither measured nor crossed
      const double d = static_cast<double>(raw) * kInvScale;
      // The ray passes the points at least see_through_margin_px of disparity and one cell
      // short of its pixel: a surface's rows never see through the cell they end in.
      const double z_short = fb / d - geometry.resolution_m;
      const double d_min = std::max(d + params.see_through_margin_px,
                                    z_short > 0.0 ? fb / z_short : std::numeric_limits<double>::infinity());
      const int q_short = rays.last_at_or_before(d_min);
      auto* column = &columns[static_cast<std::size_t>(u) * per_column];
      for (int k = 0; k < used; ++k) {
        const SliceRange& r = ranges[static_cast<std::size_t>(k)];
        if (!r.any) continue;
        auto* crossed = column + static_cast<std::size_t>(k) * 2 * stride;
        auto* measured = crossed + stride;
        ++measured[r.m0];
        --measured[r.m1 + 1];
        // Crossed: the slice's samples up to the last one the ray passes.
        int c1 = r.m1;
        if (r.w_lo < d_min) {
          if (!(r.w_hi >= d_min)) continue;
          c1 = q_short;
        }
        if (r.m0 > c1) continue;
        ++crossed[r.m0];
        --crossed[c1 + 1];
      }
    }
  }
  // Running sums along each column, all slices at once: a sample's grid cell is found once.
  std::array<int, kMaxSeeThroughSlices> crossed{};
  std::array<int, kMaxSeeThroughSlices> measured{};
  for (int u = 0; u < width; ++u) {
    const auto* column = &columns[static_cast<std::size_t>(u) * per_column];
    crossed.fill(0);
    measured.fill(0);
    for (int q = 0; q < samples; ++q) {
      std::int64_t cell = -2;  // not looked up yet
      for (int k = 0; k < used; ++k) {
        const auto* crossed_diff = column + static_cast<std::size_t>(k) * 2 * stride;
        int& c = crossed[static_cast<std::size_t>(k)];
        int& m = measured[static_cast<std::size_t>(k)];
        c += crossed_diff[q];
        m += crossed_diff[stride + static_cast<std::size_t>(q)];
        if (m < params.free_min_rays || c == 0) continue;
        if (cell == -2) cell = ray_cell(cam, camera_to_vehicle, geometry, u, rays.depth(q));
        if (cell < 0) continue;
        float& sh = share[static_cast<std::size_t>(k) * cells + static_cast<std::size_t>(cell)];
        sh = std::max(sh, static_cast<float>(c) / static_cast<float>(m));
      }
    }
  }
  int seen = 0;
  for (std::size_t i = 0; i < cells; ++i) {
    for (int k = 0; k < slices; ++k) {
      if (share[static_cast<std::size_t>(k) * cells + i] > 0.0F) {
        ++seen;
        break;
      }
    }
  }
  return seen;
}

void discount_seen_through(std::span<const float> c_slice, std::span<const float> share,
                           const StereoModelParams& params, std::span<float> c_total, std::span<float> c_band) {
  const auto slices = static_cast<std::size_t>(std::max(params.see_through_slices, 0));
  const std::size_t cells = c_total.size();
  if (slices == 0 || c_slice.size() != slices * cells || share.size() != slices * cells) return;
  if (!(params.alpha_a > 0.0)) return;  // m(O) = conf·tanh(0) = 0 everywhere: nothing to discount
  const bool banded = c_band.size() == cells;
  for (std::size_t i = 0; i < cells; ++i) {
    const float c = c_total[i];
    if (!(c > 0.0F)) continue;
    double kept = 0.0;
    double all = 0.0;
    for (std::size_t k = 0; k < slices; ++k) {
      const double e = c_slice[k * cells + i];
      kept += e * (1.0 - std::clamp(static_cast<double>(share[k * cells + i]), 0.0, 1.0));
      all += e;
    }
    if (!(all > 0.0)) continue;
    // m(O) = conf·tanh(α_a·c) times the kept share, as the count that gives it.
    const double v = std::tanh(params.alpha_a * c) * (kept / all);
    const auto discounted = static_cast<float>(std::atanh(std::min(v, kMaxEvidence)) / params.alpha_a);
    if (banded) c_band[i] = c_band[i] * (discounted / c);
    c_total[i] = discounted;
  }
}

int fill_stereo_grid(std::span<const float> c_total, const StereoModelParams& params, EvidenceGrid& sg,
                     std::span<const float> c_band, std::span<float> hidden, std::span<const float> free_mass) {
  const std::size_t n = std::min(c_total.size(), sg.cells());
  const bool banded = params.laser_band.enabled && c_band.size() >= n && hidden.size() >= n;
  if (!banded) std::fill(hidden.begin(), hidden.end(), 0.0F);
  const auto max_in_band = static_cast<float>(params.hidden_max_in_band_frac);
  const bool with_free = free_mass.size() >= n;
  auto e = sg.empty();
  auto f = sg.free();
  auto o = sg.occ();
  auto om = sg.omega();
  const auto conf = static_cast<float>(params.confidence);
  const auto alpha = static_cast<float>(params.alpha_a);
  int occupied = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const float c = c_total[i];
    const float m_occ = c > 0.0F ? conf * std::tanh(alpha * c) : 0.0F;
    e[i] = 0.0F;
    const float m_free = with_free ? free_mass[i] : 0.0F;
    // Total conflict (both certain, possible only with confidences of 1) keeps the occupied
    // evidence: the pixels that landed in the cell outweigh the rays that passed it.
    if (m_free > 0.0F && m_occ * m_free < 1.0F - 1e-6F) {
      // Dempster: {O: m_occ} ⊕ {F: m_free}, the conflict m_occ·m_free normalised away.
      const float norm = 1.0F / (1.0F - m_occ * m_free);
      f[i] = m_free * (1.0F - m_occ) * norm;
      o[i] = m_occ * (1.0F - m_free) * norm;
      om[i] = (1.0F - m_occ) * (1.0F - m_free) * norm;
    } else {
      f[i] = 0.0F;
      o[i] = m_occ;
      om[i] = 1.0F - m_occ;
    }
    occupied += m_occ > 0.0F ? 1 : 0;
    if (banded) hidden[i] = m_occ > 0.0F && c_band[i] <= max_in_band * c ? o[i] : 0.0F;
  }
  return occupied;
}

LaserBand laser_band_from_mounting(const Pose3& scanner_in_vehicle, std::uint8_t layer_mask, const StereoCamera& camera,
                                   double half_beam_rad) {
  double lowest = std::numeric_limits<double>::infinity();
  double highest = -lowest;
  for (int k = 0; k < kLdmrsLayerCount; ++k) {
    if ((layer_mask & (1U << k)) == 0) continue;
    lowest = std::min(lowest, kLdmrsLayerElevationRad[static_cast<std::size_t>(k)] - half_beam_rad);
    highest = std::max(highest, kLdmrsLayerElevationRad[static_cast<std::size_t>(k)] + half_beam_rad);
  }
  LaserBand band;
  if (!std::isfinite(lowest)) return band;
  // A point of the camera frame (x forward, z down) lies H = h − x·sinθ − z·cosθ above the ground
  // of a camera at height h pitched down by θ (the ground the V-disparity heights refer to).
  const Pose3 scanner_in_camera = camera.camera_to_vehicle.inverse() * scanner_in_vehicle;
  const double h = camera.nominal_height_m;
  const double st = std::sin(camera.nominal_pitch_rad);
  const double ct = std::cos(camera.nominal_pitch_rad);
  // Each plane straight ahead is a line H(x): sampled at two beam lengths.
  const auto line = [&](double elevation, double& a, double& b) {
    const Eigen::Vector3d dir(std::cos(elevation), 0.0, -std::sin(elevation));  // elevation + = up, z down
    const Eigen::Vector3d p1 = scanner_in_camera * (5.0 * dir);
    const Eigen::Vector3d p2 = scanner_in_camera * (30.0 * dir);
    const double h1 = h - p1.x() * st - p1.z() * ct;
    const double h2 = h - p2.x() * st - p2.z() * ct;
    b = (h2 - h1) / (p2.x() - p1.x());
    a = h1 - b * p1.x();
  };
  line(lowest, band.low_m, band.low_slope);
  line(highest, band.high_m, band.high_slope);
  band.enabled = std::isfinite(band.low_m) && std::isfinite(band.high_m) && std::isfinite(band.low_slope) &&
                 std::isfinite(band.high_slope);
  return band;
}

void stereo_view_mask(const ScaledCamera& cam, const Pose3& camera_to_vehicle, const StereoModelParams& params,
                      const GridGeometry& geometry, std::span<std::uint8_t> in_view) {
  if (in_view.size() != geometry.cells()) return;
  const auto [near_m, far_m] = u_disparity_depth_range(cam, params);
  const Pose3 vehicle_to_camera = camera_to_vehicle.inverse();
  for (int iy = 0; iy < geometry.height; ++iy) {
    for (int ix = 0; ix < geometry.width; ++ix) {
      const Eigen::Vector3d p = vehicle_to_camera * Eigen::Vector3d(geometry.centre_x(ix), geometry.centre_y(iy), 0.0);
      bool seen = p.x() >= near_m && p.x() <= far_m;
      if (seen) {
        const double u = cam.cx_px + cam.f_px * p.y() / p.x();  // y right: columns grow to the right
        seen = u >= 0.0 && u < cam.width;
      }
      in_view[geometry.index(CellIndex{ix, iy})] = seen ? 1 : 0;
    }
  }
}

}  // namespace evigrid
