// Settings of the stereo path: the camera (intrinsics, baseline, extrinsics), image preparation,
// disparity, and the evidential stereo model of the seed (Valente et al., Sec. III-B).
// Plain value structs with defaults; tools/config/stereo_config.cpp fills and validates them.
//
// Pixel-valued model parameters (disparity range, block size, σu, σd, count threshold) are in
// pixels of the PROCESSING resolution. The defaults are the seed's, which ran at half resolution
// (seed-parameters.md: images scaled ×0.5), i.e. the default processing resolution 640×480 of the
// 1280×960 XB3; a config that changes `scale` should scale them too (documented in the YAML files).
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <string>

#include "evigrid/geometry.hpp"

namespace evigrid {

/// A rectified stereo pair as the matcher sees it, at the INPUT resolution. After rectification the
/// two cameras share fx = fy = f and (cx, cy); the right camera sits `baseline_m` to the right (+y).
struct StereoCamera {
  int width = 1280;            // input image size [px]
  int height = 960;
  double f_px = 983.044006;    // focal length [px] (RobotCar stereo_wide_left)
  double cx_px = 643.646973;   // principal point [px]
  double cy_px = 493.378998;
  double baseline_m = 0.239983;  // wide pair
  /// Left camera frame (x forward, y right, z down) → vehicle frame. RobotCar: identity (the
  /// vehicle frame is the stereo camera frame, stereo.txt is all zeros).
  Pose3 camera_to_vehicle = Pose3::Identity();
  std::array<double, 6> extrinsics_xyzrpy = {0, 0, 0, 0, 0, 0};  // the same, as configured [m, rad]
  /// Nominal mounting over flat ground, the fallback ground when no line is fitted: height of the
  /// camera above the road [m] and pitch of the optical axis below the horizon [rad, + = down].
  double nominal_height_m = 1.8;
  double nominal_pitch_rad = 0.0;
};

/// The same camera at the processing resolution (after downscaling by `scale`).
struct ScaledCamera {
  int width = 640;
  int height = 480;
  double f_px = 0.0;
  double cx_px = 0.0;
  double cy_px = 0.0;
  double baseline_m = 0.0;
};

/// Camera intrinsics scaled by `scale`, pixel centres kept (u' + 0.5 = s·(u + 0.5)).
ScaledCamera scale_camera(const StereoCamera& cam, double scale);

enum class BayerPattern : std::uint8_t {
  kFromMessage,  // what the StereoPair says (its PixelFormat)
  kMono,         // already grey
  kGBRG,         // RobotCar XB3: row 0 = G B, row 1 = R G
  kGRBG,
  kRGGB,
  kBGGR,
};

enum class Rectification : std::uint8_t {
  kNone,         // images already rectified (the simulator writes rectified images)
  kMaps,         // per-camera remap tables: a RobotCar distortion LUT or OpenCV calibration maps
};

struct ImagePrepParams {
  BayerPattern pattern = BayerPattern::kFromMessage;
  Rectification rectification = Rectification::kNone;
  /// Processing scale: 0.5 turns 1280×960 into 640×480 (the seed's half resolution).
  double scale = 0.5;
  /// kMaps from RobotCar distortion LUTs: the files (models/<name>_distortion_lut.bin). The core
  /// never opens them; the composition root loads them (drivers/common/distortion_lut.hpp). Live cameras
  /// get their maps from maps_from_calibration() instead.
  std::string lut_left_path;
  std::string lut_right_path;
  /// kMaps for live cameras: an OpenCV FileStorage stereo calibration (load_stereo_calibration()),
  /// from which the composition root builds the maps once at start-up (maps_from_calibration())
  /// and takes the rectified camera (f, principal point, baseline). Empty: none.
  std::string calibration_path;
};

/// kBlockMatching: evigrid's own block matcher (stereo_block_matcher.hpp), the algorithm of
/// cv::StereoBM (x-Sobel prefilter, SAD, texture and uniqueness checks, speckle filter) with
/// buffers allocated once; kOpenCvBlockMatching: cv::StereoBM itself (allocates per call).
enum class MatcherKind : std::uint8_t { kBlockMatching, kSemiGlobal, kOpenCvBlockMatching };

struct DisparityParams {
  /// Block matching as the seed (15-px blocks, disparity 0–32); SGBM is the denser alternative.
  /// Both block matchers take the same knobs and give the same disparities.
  MatcherKind matcher = MatcherKind::kBlockMatching;
  int num_disparities = 32;  // multiple of 16 [px]
  int block_size = 15;       // BM block (odd, ≥ 5) [px]
  int sgbm_block_size = 5;   // SGBM block (odd, ≥ 1): SGBM's path costs smooth, a small block suffices [px]
  int uniqueness_ratio = 10;   // [%], rejects ambiguous matches
  int texture_threshold = 10;  // BM only: minimum block texture, else invalid
  int speckle_window = 100;    // speckle filter region size [px], 0 off
  int speckle_range = 2;       // max disparity variation inside a speckle [px]
  int prefilter_cap = 31;      // 1…63
  int sgbm_p1 = 0;             // SGBM smoothness penalties; 0: OpenCV's usual 8·bs² and 32·bs²
  int sgbm_p2 = 0;
  bool sgbm_3way = true;       // MODE_SGBM_3WAY: faster, nearly the same quality
};

/// The heights above the ground that the laser's scan planes sweep, as two lines in the ground
/// range r from the vehicle origin: a point at height H and range r is in band when
/// low_m + low_slope·r ≤ H ≤ high_m + high_slope·r. laser_band_from_mounting() (stereo_model.hpp)
/// derives them from the scanner's extrinsic, its layers and the camera's nominal mounting.
struct LaserBand {
  bool enabled = false;
  double low_m = 0.0;
  double low_slope = 0.0;   // [m/m]
  double high_m = 0.0;
  double high_slope = 0.0;  // [m/m]
  [[nodiscard]] bool contains(double height_m, double range_m) const {
    return !enabled || (height_m >= low_m + low_slope * range_m && height_m <= high_m + high_slope * range_m);
  }
  [[nodiscard]] bool below(double height_m, double range_m) const {
    return enabled && height_m < low_m + low_slope * range_m;
  }
};

/// StereoModelParams::see_through_slices: the most height slices (the config refuses more).
inline constexpr int kMaxSeeThroughSlices = 32;

struct StereoModelParams {
  // --- frame checks: a frame failing them is skipped (counted by the caller), SG stays vacuous.
  double min_texture_stddev = 2.0;   // grey-level standard deviation of the left image
  double min_valid_fraction = 0.01;  // of the pixels with a usable disparity

  // --- rows of interest. The seed uses rows 300–750 of the 960-row image (sky and bonnet out).
  // The top is kept at 0 here: the height band already rejects what is above max_height_m, and
  // rows above 300 hold a raised gate or an open door at 5–10 m. The bottom is the seed's: below
  // it the ground is closer than the 32-disparity range can match.
  double roi_top_frac = 0.0;
  double roi_bottom_frac = 0.78125;  // 750 / 960

  // --- V-disparity ground fit (Labayrade's V-disparity, the seed's ref. [vdisparity]).
  int vdisp_min_count = 8;         // a V-disparity cell takes part in the fit from this count [px]
  int ransac_iterations = 200;
  double ransac_tolerance_px = 1.0;  // a row's ground disparity within this of the line [px]
  std::uint32_t ransac_seed = 12345;  // deterministic: the same frame gives the same line
  double min_inlier_frac = 0.25;   // of the ROI rows, else fallback to the nominal line
  /// A fitted line is accepted only if the camera height and pitch it implies lie this close to
  /// the nominal mounting; otherwise the nominal line is used (and reported).
  double max_height_dev_m = 0.6;
  double max_pitch_dev_rad = 0.08;

  // --- obstacle pixels: between these heights above the fitted ground (Sec. III-B-2).
  double min_height_m = 0.25;
  double max_height_m = 3.5;

  // --- U-disparity (seed: d in [5, 25], bins with more than 10 pixels kept).
  int udisp_min_disparity = 5;
  int udisp_max_disparity = 25;
  int udisp_min_count = 11;  // "more than 10"
  /// 0: off (the seed's). > 0: adjacent disparity bins of one image column whose mean disparities
  /// lie closer than this [px] are one U-disparity cell at their joint mean, kept by their joint
  /// count. One surface's pixels (matching noise σ_d) straddling a bin boundary otherwise make two
  /// cells, each biased away from the surface by about σ_d (far ahead, metres: 0.2 px is 2 m at 34 m).
  double udisp_merge_px = 0.0;

  // --- Gaussian projection of each kept (u, d) cell (Sec. III-B-3/4).
  double sigma_u_px = 20.0;
  double sigma_d_px = 0.5;
  int window_forward_cells = 7;  // odd window of cells around μ (seed: 5 × 7)
  int window_lateral_cells = 5;
  double alpha_a = 0.3;          // m(O) = conf · tanh(α_a · C_total)
  double confidence = 0.7;       // camera confidence: m(O) = 0.7·p, m(Ω) = 1 − 0.7·p
  double max_range_m = 40.0;     // no evidence beyond (d at 40 m is ≈ 3 px at half resolution)

  // --- what the laser can see (the fusion's rule "laser free evidence vouches only for the scan
  // planes", sensor_fusion.hpp): obstacle pixels whose height lies outside the band of heights
  // the laser planes sweep at their ground range are out of band; a cell whose occupied evidence
  // comes (almost) only from such pixels is an obstacle the laser cannot see, and its m(O) is
  // also written to the stereo stage's hidden plane.
  bool use_laser_band = true;          // config: a mapping session derives laser_band from the LD-MRS
  LaserBand laser_band;                // disabled: no pixel is out of band, the hidden plane stays 0
  double hidden_max_in_band_frac = 0.2;  // a cell is hidden when at most this share of its evidence is in band
  /// Whether pixels under the band (low obstacles far ahead that the rising planes pass over) count
  /// as hidden too: physically they are (no plane sweeps them), so on by default; off trades real
  /// low structure for fewer stereo ghosts, which far ahead all lie under the band.
  bool hidden_below_band = true;

  // --- camera free space (an option beyond the seed, whose stereo m(F) = 0; stereo_model.hpp).
  bool free_space = false;
  double free_confidence = 0.7;  // m(F) of a cell every obstacle height of which a ray crossed
  double free_margin_px = 0.5;   // a ray frees what lies this much disparity in front of its pixel
  int free_min_rays = 3;         // pixels beyond a point of a column before it counts as crossed

  // --- two options beyond the seed against evidence in front of a surface (README "Camera
  // see-through and peak spread (options)"; stereo_model.hpp).
  /// Each U-disparity cell puts conf·tanh(α_a·its pixels) in the window cell at the Gaussian's
  /// peak and that times the Gaussian's ratio to its peak elsewhere (cells combined as independent
  /// evidence), instead of the seed's C_total = Σ pixels·weight / Σ weights through tanh: a cell
  /// 2σ in front of a facade column of tens of pixels no longer saturates.
  bool peak_spread = false;
  /// 0: off. N: the obstacle heights [min_height_m, max_height_m] in N slices; a cell's m(O) is
  /// multiplied by the share of its evidence, slice by slice, that the frame's own rays at that
  /// height did not pass through to a farther pixel (the camera saw through it there).
  int see_through_slices = 0;  // at most kMaxSeeThroughSlices
  /// A row's ray passes the points at least this much disparity and one grid cell in front of its
  /// pixel: its own surface's cell is never seen through, a ghost a cell in front of it is.
  double see_through_margin_px = 0.1;
};

/// The image rows [begin, end) of an image `height` rows high that the stereo model processes:
/// roi_top_frac and roi_bottom_frac of its height, the top rounded down, the bottom up.
struct RoiRows {
  int begin = 0, end = 0;
};
[[nodiscard]] inline RoiRows roi_rows(double top_frac, double bottom_frac, int height) {
  return {static_cast<int>(std::floor(top_frac * height)), static_cast<int>(std::ceil(bottom_frac * height))};
}

struct StereoParams {
  StereoCamera camera;
  ImagePrepParams image;
  DisparityParams disparity;
  StereoModelParams model;
};

}  // namespace evigrid
