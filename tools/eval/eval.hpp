// Scoring a run against the simulator's ground truth (evigrid eval): occupied-cell precision and
// recall of the laser-only, stereo-only and fused global grids (overall and for the obstacles no
// laser layer hit), and the static/dynamic scores of the life-long layer (SA, DA, AA).
//
// Everything is computed on the truth raster (its finer resolution): each map layer is sampled at
// the centre of every truth cell. Definitions (also in the README):
// - predicted occupied: m(O) ≥ occupied_threshold;
// - evaluated region: every truth cell a simulated sensor observed (label ≠ 0), whatever the
//   evaluated maps made of it, the same region for the three grids: a cell a map left vacuous is
//   scored (a surface cell there is a miss), so a map that observes less cannot score better (until
//   session 13 the region was the cells the fused map observed, m(Ω) < observed_threshold, and a
//   change that left far cells vacuous raised the recalls). fused_observed_cells counts the
//   region cells the fused map observed (its coverage);
// - truth surface: static-occupied cells (label 2) 8-adjacent to a free cell (label 1): what a
//   sensor can see of an obstacle;
// - recall: surface cells in the region with a predicted-occupied cell within tolerance_m; the
//   unhit recall counts the same over the obstacles no laser point hit (leaving out, as
//   unhit_near_hit, their cells within tolerance_m of an obstacle the laser hit, static or moving:
//   a prediction there matches that obstacle as well, as the gate arm's cells beside its post), and
//   unhit_obstacles lists
//   them one by one with the closest distance of the vehicle (vehicle.csv) to their cells and
//   their surface cells a sensor saw while moving (truth_seen_moving_ms > 0), recalled or not; the
//   near unhit recall counts only the unhit obstacles the vehicle came within unhit_near_m of
//   (default 20 m: where the stereo model's depth error, Z²·σd/(f·b) with σd 0.25 px and the
//   simulated XB3's f·b of 236 px·m, reaches the 0.5 m tolerance; an obstacle seen only from
//   farther cannot be placed within tolerance by any camera of that baseline). Without
//   vehicle.csv no obstacle is near;
// - precision: predicted-occupied cells in the region within tolerance_m of a static-occupied cell,
//   over those plus the ones near no occupied truth at all (false positives). Predicted-occupied
//   cells near only moving-object cells (label 3) are counted apart as trail cells;
// - SA: static surface cells seen long enough that end FO, over those seen long enough. "Seen long
//   enough": the fused map holds the cell occupied and the truth had it in view long enough for the
//   life-long accumulator to fill, counted in the accumulator's own currency: at least
//   min_seen_moving_s speed-scaled seconds (truth_seen_moving_ms.png: each observing frame adds the
//   time since the cell's previous one, at most 0.25 s, times min(1, speed / 3 m/s); default 1.5 s
//   = accumulator_s), and at least min_seen_frames sensor frames (truth_seen_frames.png, LD-MRS
//   scans + stereo frames; 43 = 1.5 s at the simulated 28.5 frames/s). The accumulator stands still
//   while the vehicle does (a waiting pedestrian must not become FO), so a static cell seen only
//   from a standing car, or glimpsed for a few frames, cannot be expected to be fixed: it is not
//   scored (it is counted in static_cells_short). min_seen_moving_s 0 drops the speed condition
//   (and the file is not read). sa_seen: the same over every static surface cell seen long enough,
//   held occupied by the fused map or not (issue 7's wording: a static cell the map ends free or
//   vacuous counts against it; SA leaves it to the recall);
// - DA: moving-object cells (label 3) in the region that do not end FO, over those cells; a
//   moving-object cell within tolerance_m of static structure is not scored (counted in
//   dynamic_near_static): at that distance the detection scores above already count an occupied
//   prediction as the static obstacle, and a map cell covering a pole and the pavement beside it
//   cannot be both; AA = √(SA·DA). Of the moving-object cells ending FO, dynamic_fo_unseen counts
//   those the truth saw in fewer than min_seen_vacated_frames sensor frames after the last moving
//   object left them (truth_seen_vacated_frames.png): no sensor saw them empty long enough to
//   release them (default 9: lifelong.release_s 0.3 s at the simulator's 28.5 frames/s), so such
//   a cell tells of what the sensors never saw, not of evidence the mapping ignored. It does not
//   change DA; without the file it is unknown (vacated_known false, JSON null).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace evigrid::eval {

struct EvalParams {
  double occupied_threshold = 0.5;   // m(O) at or above: occupied
  double observed_threshold = 0.99;  // m(Ω) below: observed
  double tolerance_m = 0.5;          // distance within which a prediction matches the truth
  int min_seen_frames = 43;          // SA scores static cells observed in at least this many frames
  double min_seen_moving_s = 1.5;    // ... and in view at least this many speed-scaled seconds
  double unhit_near_m = 20.0;        // the near unhit recall: obstacles the vehicle came within this of
  int min_seen_vacated_frames = 9;   // a moving-object cell seen empty in fewer frames: dynamic_fo_unseen
  double distance_band_m = 2.0;      // by_distance: bands this wide of distance from the vehicle's path
  int distance_bands = 10;           // ... this many, the last open (at least distance_band_m × (N − 1))
};

/// The detection scores of the cells whose centre lies in [from_m, to_m) of the vehicle's path
/// (vehicle.csv, the polyline through its rows): where a grid is right and wrong, near the path
/// or far to the side. to_m < 0: the last band, open.
struct DistanceBand {
  double from_m = 0.0;
  double to_m = 0.0;
  std::uint64_t surface_cells = 0;
  std::uint64_t recalled = 0;
  std::uint64_t true_positive = 0;
  std::uint64_t false_positive = 0;
  std::uint64_t trail = 0;
};

struct DetectionScore {
  std::uint64_t surface_cells = 0;     // truth surface cells in the evaluated region
  std::uint64_t recalled = 0;
  std::uint64_t predicted = 0;         // predicted-occupied cells in the region
  std::uint64_t true_positive = 0;
  std::uint64_t false_positive = 0;
  std::uint64_t trail = 0;             // predicted occupied where only moving objects ever were
  double recall = 0.0;
  double precision = 0.0;
  // The same recall over the obstacles that no simulated laser point ever hit.
  std::uint64_t unhit_surface_cells = 0;
  std::uint64_t unhit_recalled = 0;
  double unhit_recall = 0.0;
  // The same over the unhit obstacles the vehicle came within unhit_near_m of.
  std::uint64_t unhit_near_surface_cells = 0;
  std::uint64_t unhit_near_recalled = 0;
  double unhit_near_recall = 0.0;
  /// The counts above (surface, recalled, true and false positives, trail) by distance from the
  /// vehicle's path, EvalParams::distance_bands bands; empty without vehicle.csv.
  std::vector<DistanceBand> by_distance;
};

struct LifelongScore {
  std::uint64_t static_cells = 0;        // static surface cells held occupied and seen long enough
  std::uint64_t static_fo = 0;
  std::uint64_t static_cells_short = 0;  // held occupied but not seen long enough (min_seen_*)
  // SA as issue 7 words it: every static surface cell seen long enough, whether or not the fused
  // map holds it occupied (a cell it ends free or vacuous is a miss here too, not only in recall).
  std::uint64_t static_seen_cells = 0;
  std::uint64_t static_seen_fo = 0;
  double sa_seen = 0.0;
  std::uint64_t dynamic_cells = 0;       // moving-object cells in the region, away from static
  std::uint64_t dynamic_fo = 0;          // must be 0: a moving object never ends FO
  std::uint64_t dynamic_near_static = 0; // moving-object cells within tolerance_m of static, unscored
  bool vacated_known = false;            // truth_seen_vacated_frames.png was there
  std::uint64_t dynamic_fo_unseen = 0;   // of dynamic_fo: seen empty in < min_seen_vacated_frames frames
  double sa = 0.0;
  double da = 0.0;
  double aa = 0.0;
  std::uint64_t state_counts[5] = {0, 0, 0, 0, 0};  // U, CF, CU, CO, FO over the region
};

/// One obstacle no laser point hit (obstacles.csv laser_hits 0) with surface cells in the region:
/// how much of it each grid recalls, and how close the vehicle came (so a miss can be told from an
/// obstacle only ever seen from afar).
struct UnhitObstacleScore {
  int id = 0;
  std::string cls;                   // obstacles.csv class
  std::uint64_t surface_cells = 0;   // its truth surface cells in the evaluated region
  std::uint64_t laser_recalled = 0;
  std::uint64_t stereo_recalled = 0;
  std::uint64_t fused_recalled = 0;
  double closest_m = -1.0;           // nearest the vehicle origin came to those cells; −1 without vehicle.csv
  /// Of those surface cells, the ones a sensor saw while moving (truth_seen_moving_ms > 0: a camera
  /// pixel or a laser point on them, not a ray passing over), and how many of them each grid
  /// recalled: a diagnosis of how much of the obstacle could be seen at all. False when the truth
  /// has no truth_seen_moving_ms.png (or eval.min_seen_moving_s is 0 and it is not read).
  bool seen_known = false;
  std::uint64_t seen_surface_cells = 0;
  /// Its surface cells in the region within tolerance_m of an obstacle the laser hit, not scored
  /// (not in surface_cells): there a prediction matches that obstacle as well.
  std::uint64_t near_hit_cells = 0;
  std::uint64_t laser_recalled_seen = 0;
  std::uint64_t stereo_recalled_seen = 0;
  std::uint64_t fused_recalled_seen = 0;
};

/// From OUT/metrics.csv: per frame, the mean specificity over all cells of the fused global grid
/// against the laser-only and stereo-only grids' (issue 7: fused above both in every frame).
struct SpecificityScore {
  bool present = false;                 // OUT/metrics.csv was there
  std::uint64_t frames = 0;             // its rows
  std::uint64_t fused_above_both = 0;   // frames with fused > laser and fused > stereo
  double min_margin = 0.0;              // smallest fused − max(laser, stereo) over the frames
  std::int64_t min_margin_frame = -1;   // the frame (metrics.csv `frame`) where it is smallest
};

/// Reads `file` (metrics.csv, tools/output/metrics.hpp); absent: present = false. A malformed row
/// throws std::runtime_error naming the file and line.
SpecificityScore score_specificity(const std::filesystem::path& file);

struct EvalResult {
  std::uint64_t region_cells = 0;
  /// Of those, the cells the fused map observed (m(Ω) < observed_threshold): its coverage.
  std::uint64_t fused_observed_cells = 0;
  /// Surface cells of unhit obstacles in the region within tolerance_m of an obstacle the laser hit
  /// (static or moving; or one obstacles.csv does not list): not scored in any unhit recall (a
  /// prediction there matches that obstacle too).
  std::uint64_t unhit_near_hit = 0;
  double truth_resolution_m = 0.0;
  double map_resolution_m = 0.0;
  DetectionScore laser;
  DetectionScore stereo;
  DetectionScore fused;
  LifelongScore lifelong;
  std::vector<UnhitObstacleScore> unhit_obstacles;  // by id
  SpecificityScore specificity;                     // OUT/metrics.csv
};

/// Scores OUT (a run's output folder holding map/) against TRUTH (the simulator's folder, or its
/// ground_truth/ subfolder). Throws std::runtime_error naming the file for missing or bad input.
/// With `errors_png`, also writes where the fused grid is right and wrong: one pixel per truth cell,
/// north up and east right as map_lifelong.png (truth cell (iy, ix) at pixel row W−1−ix, column
/// iy), colours kError* below.
EvalResult evaluate(const std::filesystem::path& out, const std::filesystem::path& truth, const EvalParams& params,
                    const std::filesystem::path& errors_png = {});

/// Colours (B, G, R) of the error picture: outside the evaluated region, region (free truth),
/// static structure in the region, a true positive, a false positive, a trail (occupied where
/// only moving objects were), a truth surface cell no prediction recalled.
struct ErrorColour {
  std::uint8_t b, g, r;
};
inline constexpr ErrorColour kErrorOutside{0, 0, 0};
inline constexpr ErrorColour kErrorRegion{40, 40, 40};
inline constexpr ErrorColour kErrorStatic{130, 130, 130};
inline constexpr ErrorColour kErrorTruePositive{0, 200, 0};
inline constexpr ErrorColour kErrorFalsePositive{0, 0, 255};
inline constexpr ErrorColour kErrorTrail{255, 128, 0};
inline constexpr ErrorColour kErrorMissed{255, 0, 255};

/// JSON with the documented field names.
std::string to_json(const EvalResult& r, const EvalParams& params);
/// A human-readable table (`params` for the near radius in its heading).
std::string to_table(const EvalResult& r, const EvalParams& params);
/// The headline figures of `run` beside those of `baseline` (scored with the same truth and
/// parameters: evigrid eval --baseline), one line each with the change: percentages in points,
/// counts in cells; "-" where a run had nothing to score.
std::string compare_table(const EvalResult& baseline, const EvalResult& run, const EvalParams& params);

}  // namespace evigrid::eval
