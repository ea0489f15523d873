// The evidential stereo sensor model of the seed (Valente et al., Sec. III-B), as free functions
// over OpenCV matrices and spans, one per step:
//   1. V-disparity (per image row, a histogram of disparities) and a robust ground-line fit;
//   2. obstacle pixels between a minimum and a maximum height above that ground;
//   3. U-disparity (per image column, a histogram of obstacle disparities), cells over a count;
//   4. each kept (u, d) projected by G_D with the Jacobian-linearised Gaussian, accumulated into
//      C_total per grid cell, and m(O) = conf·tanh(α_a·C_total) (the seed's Eq. for m_SG).
//
// Flat-ground geometry used throughout (derived here, the paper leaves it to ref. [vdisparity]):
// a camera at height h above a plane, optical axis pitched down by θ, sees the road at image row v
// with disparity d_g(v) = (b/h)·(cosθ·(v − v0) + f·sinθ) — a line d = a·v + c in V-disparity with
// a = b·cosθ/h and horizon row v_h = −c/a = v0 − f·tanθ. A pixel (v, d) lies
// H = h·(d − d_g(v))/d above that plane (exact for the plane, any θ).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "evigrid/grid.hpp"
#include "evigrid/stereo_params.hpp"

namespace evigrid {

enum class GroundSource : std::uint8_t { kFitted, kNominal };

/// The ground as a V-disparity line d = slope·v + intercept (processing-resolution pixels).
struct GroundLine {
  double slope = 0.0;      // a [px of disparity per row]
  double intercept = 0.0;  // c [px]
  double height_m = 0.0;   // camera height above the ground it implies
  double pitch_rad = 0.0;  // optical axis below the horizon it implies (+ = down)
  int inlier_rows = 0;     // rows supporting the fit (0 for the nominal line)
  GroundSource source = GroundSource::kNominal;
  [[nodiscard]] double disparity_at(double v) const { return slope * v + intercept; }
};

/// The line a camera at `height_m` and `pitch_rad` sees (the fallback when no ground is found).
GroundLine ground_line_from_mounting(const ScaledCamera& cam, double height_m, double pitch_rad);
/// Height and pitch implied by a line (inverse of the above); false for a non-physical slope ≤ 0.
bool mounting_from_line(const ScaledCamera& cam, double slope, double intercept, double& height_m,
                        double& pitch_rad);

/// V-disparity: vdisp (rows × num_disparities, CV_32SC1) counts, per row, the valid pixels of each
/// integer disparity (rounded). Returns the number of valid pixels.
int compute_v_disparity(const cv::Mat& disparity16, int num_disparities, cv::Mat& vdisp);

/// Robust ground fit on the V-disparity rows [row_begin, row_end): RANSAC over cells with at least
/// vdisp_min_count pixels (two-cell hypotheses, scored by the pixels within ±tolerance of the line
/// in each row), then a count-weighted least-squares refinement on the inliers. The line is
/// accepted only when it implies a camera height and pitch within max_*_dev of the nominal mounting
/// and at least min_inlier_frac of the rows where that ground is matchable support it; otherwise
/// the nominal line (source kNominal) — documented fallback, the caller counts it.
/// Deterministic: the RANSAC generator is seeded from params.ransac_seed.
GroundLine fit_ground_line(const cv::Mat& vdisp, const ScaledCamera& cam, const StereoCamera& nominal,
                           const StereoModelParams& params, int row_begin, int row_end);

/// Classifies the valid pixels of rows [row_begin, row_end) by their height above `ground`:
/// ground_mask = 255 where |H| < min_height, obstacle_mask = 255 where min ≤ H ≤ max; and
/// accumulates the U-disparity of the obstacle pixels with disparity in
/// [udisp_min_disparity, udisp_max_disparity]: ucount (num_disparities × width, CV_32SC1) counts
/// them per (integer d, u), usum (CV_32FC1) sums their sub-pixel disparities so that a kept cell
/// is projected at its mean disparity rather than at the bin centre. Returns the obstacle pixels.
/// With `uband`, also counts per (d, u) the obstacle pixels inside params.laser_band (height at
/// the pixel's range f·b/d within the band, or under it unless params.hidden_below_band; every
/// obstacle pixel when the band is disabled).
/// With params.see_through_slices = N > 0 and `uslice` of num_disparities × width × N entries,
/// also counts per (d, u) the obstacle pixels in each height slice (uslice[(d·width + u)·N + k],
/// slice k = [min + k·s, min + (k+1)·s), s = (max_height_m − min_height_m)/N).
int classify_and_u_disparity(const cv::Mat& disparity16, const GroundLine& ground, const StereoModelParams& params,
                             int num_disparities, int row_begin, int row_end, cv::Mat& ground_mask,
                             cv::Mat& obstacle_mask, cv::Mat& ucount, cv::Mat& usum, cv::Mat* uband = nullptr,
                             double f_times_b = 0.0, std::span<std::int32_t> uslice = {});

/// G_D of the seed (Sec. III-B-3) for a left-image column u and disparity d > 0, in the left
/// camera frame (x forward, y right): forward = f·b/d, lateral = (u − u0)·b/d. The seed writes
/// x = b/2 + (u − u0)·b/d about the baseline midpoint O_S; the b/2 is only the shift between O_S
/// and the camera whose image u is read in: here u is the left image (OpenCV's reference view)
/// and the vehicle origin is the left camera, so no offset remains. J = ∂(forward, lateral)/∂(u, d).
struct ProjectedCell {
  double forward_m = 0.0, lateral_m = 0.0;
  double j[2][2] = {{0.0, 0.0}, {0.0, 0.0}};  // rows: forward, lateral; columns: u, d
};
ProjectedCell project_gd(const ScaledCamera& cam, double u, double d);

/// The U-disparity bins that count: [max(1, udisp_min_disparity), udisp_max_disparity], the top
/// bounded by num_disparities − 1 when num_disparities > 0 (the matcher's range). Every step that
/// reads the U-disparity (classification, merged runs, projection, depth range) takes this one.
struct DisparityBins {
  int lo = 1, hi = 0;
};
[[nodiscard]] DisparityBins u_disparity_bins(const StereoModelParams& p, int num_disparities = 0);

/// The depths (forward distance from the camera) [m] whose pixels the U-disparity counts:
/// disparity in [udisp_min_disparity, udisp_max_disparity] (and at most num_disparities − 1 when
/// num_disparities > 0, the matcher's range), and no deeper than max_range_m. Nearer or farther
/// obstacle pixels give a frame no evidence; the ground truth of `evigrid sim` counts camera
/// pixels as observed only within this range.
struct DepthRange {
  double near_m = 0.0, far_m = 0.0;
};
DepthRange u_disparity_depth_range(const ScaledCamera& cam, const StereoModelParams& p, int num_disparities = 0);

/// Projects every U-disparity cell with more than the count threshold (Sec. III-B-3) into C_total
/// over `geometry` (vehicle frame), adding to c_total (size geometry.cells()): the mean of each
/// cell goes to the vehicle frame through camera_to_vehicle (z = 0 in the camera frame, i.e. the
/// seed's detection plane through the cameras), its covariance K = J·diag(σu², σd²)·Jᵀ
/// (rotated likewise), and its count is spread over the window of cells around the mean with
/// weights ∝ exp(−½·‖c_k − μ‖²_K) normalised over the window (the seed's f(U_i, c_k), Eq. of
/// C_TOTAL): each obstacle pixel brings one unit of evidence, so C_total reads "pixels per cell".
/// Returns the number of U-disparity cells projected.
/// With `uband` and a `c_band` of the same size as c_total, the in-band count of each U-disparity
/// cell is spread with the same weights into c_band (so c_band ≤ c_total cell by cell).
/// With params.peak_spread, a U-disparity cell of n pixels gives each window cell the evidence
/// v = tanh(α_a·n)·w/w_peak (w_peak the largest weight of its window), cells combine them as
/// independent (1 − Π(1 − v)), and c_total ends holding atanh(v)/α_a, the count for which the
/// seed's conf·tanh(α_a·C_total) (fill_stereo_grid) gives conf·v; c_band keeps its share of it.
/// With `uslice` (classify_and_u_disparity) and `c_slice` (N × c_total.size()), the evidence of
/// each height slice k is spread likewise into c_slice[k·cells + cell] (same units within a cell:
/// only its shares are used, discount_seen_through()).
int project_u_disparity(const cv::Mat& ucount, const cv::Mat& usum, const ScaledCamera& cam,
                        const Pose3& camera_to_vehicle, const StereoModelParams& params,
                        const GridGeometry& geometry, std::span<float> c_total, const cv::Mat* uband = nullptr,
                        std::span<float> c_band = {}, std::span<const std::int32_t> uslice = {},
                        std::span<float> c_slice = {});

/// The pixel count of the U-disparity cell each (d, u) belongs to: with params.udisp_merge_px > 0,
/// every bin of a merged run holds the run's joint count (project_u_disparity()); otherwise, and
/// outside [udisp_min_disparity, udisp_max_disparity], its own count. `counts` is ucount's size
/// (allocated once). stereo_free_space() is given it, so that a bin of a kept merged run is an
/// obstacle bin there too.
void u_disparity_run_counts(const cv::Mat& ucount, const cv::Mat& usum, const StereoModelParams& params,
                            cv::Mat& counts);

/// Camera see-through per height slice (params.see_through_slices = N > 0): for each grid cell
/// and slice k, the largest share, over the points of each image column's ray in the cell
/// (sampled every half cell within the U-disparity range), of the rows whose ray passes that point
/// at a height in slice k and whose pixel lies beyond it (by see_through_margin_px of disparity
/// and by one cell, geometry.resolution_m, of depth), among those rows with a disparity; 0 where
/// fewer than free_min_rays rows have one. Same
/// difference-array count as stereo_free_space(), one per slice, and no exception for obstacle
/// bins (a surface's own cell is not seen through at its own heights: its rows end there).
/// `columns` is scratch (resized once); share has N × geometry.cells() entries, overwritten.
/// At most kMaxSeeThroughSlices slices are counted (the config's limit). Returns the cells with
/// a non-zero share in some slice.
int stereo_see_through(const cv::Mat& disparity16, const GroundLine& ground, const ScaledCamera& cam,
                       const Pose3& camera_to_vehicle, const StereoModelParams& params,
                       const GridGeometry& geometry, int row_begin, int row_end, std::vector<std::int32_t>& columns,
                       std::span<float> share);

/// m(O) of each cell times the share of its slice evidence not seen through,
/// Σ_k c_slice_k·(1 − share_k) / Σ_k c_slice_k, written back as the count that gives it
/// (c_total = atanh(tanh(α_a·c_total)·factor)/α_a); c_band scales with c_total.
void discount_seen_through(std::span<const float> c_slice, std::span<const float> share,
                           const StereoModelParams& params, std::span<float> c_total, std::span<float> c_band);

/// Camera free space (params.free_space; the seed's stereo model has none): every valid pixel's
/// ray saw nothing between the camera and its own depth. Along image column u, at the forward
/// distance Z = f·b/D, the rows whose ray passes between min_height_m and max_height_m above the
/// ground there are those with ground-line disparity d_g(v) = D·(1 − H/h) for H in that band
/// (h: the fitted camera height); a row's ray crossed that point when its pixel's disparity is at
/// most D − free_margin_px (beyond it by the margin). The share of the band's measured rows that
/// crossed is the share of the obstacle heights seen empty there (rows without a disparity, sky
/// or a surface too plain to match, count neither way; all of them: no evidence): 1 on the
/// road in front of the first obstacle, the heights above the roof on a pavement behind a parked
/// car, all but the door's own rows under an open door. A 2D cell cannot say "free above the roof,
/// unknown below", so m_free = free_confidence · share. Nothing is freed at a disparity where the
/// column has an obstacle bin (ucount ≥ udisp_min_count; with merged bins the caller passes
/// u_disparity_run_counts() as ucount), where fewer than free_min_rays rows
/// crossed, or outside the U-disparity's range. Each column is sampled every half cell along its
/// ray; a cell keeps the largest m_free of the samples in it (order-free: deterministic).
/// `columns` is scratch (width × 2·(samples + 1), CV_32SC1, allocated once); free_mass has
/// geometry.cells() entries and is overwritten. Returns the cells given free mass.
int stereo_free_space(const cv::Mat& disparity16, const GroundLine& ground, const cv::Mat& ucount,
                      const ScaledCamera& cam, const Pose3& camera_to_vehicle, const StereoModelParams& params,
                      const GridGeometry& geometry, int row_begin, int row_end, cv::Mat& columns,
                      std::span<float> free_mass);

/// The seed's BBA per cell: m(O) = conf·tanh(α_a·C_total), m(Ω) = 1 − m(O), m(F) = m(∅) = 0.
/// Writes every cell of sg (vacuous where C_total = 0). Returns the cells with m(O) > 0.
/// With c_band and `hidden` (both of sg's size) and the laser band enabled, hidden[i] = m(O) of
/// the cells whose in-band evidence is at most hidden_max_in_band_frac of C_total (obstacles
/// the laser planes pass over or under), 0 elsewhere.
/// With free_mass (stereo_free_space(), sg's size), a cell's occupied and free evidence are
/// combined by Dempster's rule (their conflict normalised away).
int fill_stereo_grid(std::span<const float> c_total, const StereoModelParams& params, EvidenceGrid& sg,
                     std::span<const float> c_band = {}, std::span<float> hidden = {},
                     std::span<const float> free_mass = {});

/// The band of heights the laser planes sweep (LaserBand), from the scanner's pose in the vehicle
/// frame (RobotCar axes: x forward, y right, z down), the layers in `layer_mask` (bit k: layer k of
/// kLdmrsLayerElevationDeg), each widened by half_beam_rad (the LD-MRS beam is 0.8° tall), and the
/// camera's nominal mounting (height, pitch, camera_to_vehicle) that defines the ground the
/// stereo heights are measured from. The lines are those of the planes straight ahead (azimuth 0),
/// in the camera's forward distance. An empty mask gives a disabled band.
/// in_view[i] = 1 for the cells of `geometry` (vehicle frame) whose centre the camera sees with a
/// disparity the U-disparity counts: in front of the camera, inside the image columns, at a forward
/// distance between f·b/udisp_max_disparity and min(f·b/udisp_min_disparity, max_range_m).
/// Occlusion is not modelled. in_view.size() must equal geometry.cells().
void stereo_view_mask(const ScaledCamera& cam, const Pose3& camera_to_vehicle, const StereoModelParams& params,
                      const GridGeometry& geometry, std::span<std::uint8_t> in_view);

LaserBand laser_band_from_mounting(const Pose3& scanner_in_vehicle, std::uint8_t layer_mask, const StereoCamera& camera,
                                   double half_beam_rad);

}  // namespace evigrid
