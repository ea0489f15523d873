// evigrid eval: map layers sampled on the truth raster, then counted (definitions in eval.hpp).
#include "tools/eval/eval.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "tools/output/npy.hpp"
#include "tools/output/raster_geometry.hpp"

namespace evigrid::eval {

namespace {

using output::RasterGeometry;

constexpr std::uint8_t kTruthFree = 1;
constexpr std::uint8_t kTruthStatic = 2;
constexpr std::uint8_t kTruthDynamic = 3;
constexpr std::uint8_t kStateFo = 4;

cv::Mat read_png(const std::filesystem::path& file, int depth, const RasterGeometry& g) {
  if (!std::filesystem::exists(file)) throw std::runtime_error(file.string() + ": missing");
  cv::Mat m = cv::imread(file.string(), cv::IMREAD_UNCHANGED);
  if (m.empty()) throw std::runtime_error(file.string() + ": cannot decode the PNG");
  if (m.channels() != 1 || m.depth() != depth) {
    throw std::runtime_error(file.string() + ": expected a single-channel " + (depth == CV_8U ? "8" : "16") + "-bit image");
  }
  if (m.cols != g.width || m.rows != g.height) {
    throw std::runtime_error(fmt::format("{}: is {}x{}, its geometry says {}x{}", file.string(), m.cols, m.rows,
                                         g.width, g.height));
  }
  return m;
}

/// A (H, W, 4) mass raster from a .npy file, checked against its geometry.
output::NpyArray read_masses(const std::filesystem::path& file, const RasterGeometry& g) {
  output::NpyArray a = output::read_npy(file);
  if (a.shape.size() != 3 || a.shape[0] != static_cast<std::size_t>(g.height) ||
      a.shape[1] != static_cast<std::size_t>(g.width) || a.shape[2] != 4) {
    throw std::runtime_error(fmt::format("{}: shape must be ({}, {}, 4) as geometry.json says", file.string(),
                                         g.height, g.width));
  }
  return a;
}

/// A comma-separated file with a header row (obstacles.csv, metrics.csv): columns found by name,
/// rows checked against the header's width; every error names the file and the line.
class CsvFile {
 public:
  /// Opens `file`; absent: present() is false (the caller decides whether that is an error).
  explicit CsvFile(const std::filesystem::path& file) : file_(file), in_(file), present_(static_cast<bool>(in_)) {
    if (!present_) return;
    std::string line;
    if (!std::getline(in_, line)) fail("empty file, expected a header");
    header_ = split(line);
  }
  [[nodiscard]] bool present() const { return present_; }
  [[nodiscard]] std::size_t column(const std::string& name) const {
    for (std::size_t i = 0; i < header_.size(); ++i) {
      if (header_[i] == name) return i;
    }
    throw std::runtime_error(file_.string() + ":1: header has no column '" + name + "'");
  }
  /// The next non-empty row into `fields`; false at the end of the file.
  bool next(std::vector<std::string>& fields) {
    std::string line;
    while (std::getline(in_, line)) {
      ++line_;
      if (line.empty()) continue;
      fields = split(line);
      if (fields.size() != header_.size()) {
        fail(fmt::format("{} fields, the header has {}", fields.size(), header_.size()));
      }
      return true;
    }
    return false;
  }
  [[noreturn]] void fail(const std::string& what) const {
    throw std::runtime_error(fmt::format("{}:{}: {}", file_.string(), line_, what));
  }

 private:
  static std::vector<std::string> split(const std::string& line) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    std::string x;
    while (std::getline(ss, x, ',')) f.push_back(x);
    return f;
  }
  std::filesystem::path file_;
  std::ifstream in_;
  bool present_ = false;
  std::vector<std::string> header_;
  int line_ = 1;  // of the last row read (the header is line 1)
};

struct ObstacleInfo {
  std::string cls;
  bool dynamic = false;
  std::int64_t laser_hits = 0;
};

std::map<int, ObstacleInfo> read_obstacles(const std::filesystem::path& file) {
  CsvFile csv(file);
  if (!csv.present()) throw std::runtime_error(file.string() + ": missing");
  const std::size_t c_id = csv.column("id");
  const std::size_t c_class = csv.column("class");
  const std::size_t c_dyn = csv.column("dynamic");
  const std::size_t c_hits = csv.column("laser_hits");
  std::map<int, ObstacleInfo> out;
  std::vector<std::string> f;
  while (csv.next(f)) {
    try {
      ObstacleInfo info;
      info.cls = f[c_class];
      info.dynamic = std::stoi(f[c_dyn]) != 0;
      info.laser_hits = std::stoll(f[c_hits]);
      out[std::stoi(f[c_id])] = info;
    } catch (const std::exception&) {
      csv.fail("malformed row");
    }
  }
  return out;
}

/// The vehicle track (northing, easting) of vehicle.csv; empty when the file is absent.
std::vector<std::pair<double, double>> read_vehicle_track(const std::filesystem::path& file) {
  std::vector<std::pair<double, double>> track;
  std::ifstream in(file);
  if (!in) return track;
  std::string line;
  std::getline(in, line);  // header: t_us,northing_m,easting_m,...
  int line_no = 1;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty()) continue;
    std::stringstream ss(line);
    std::string t, n, e;
    if (!std::getline(ss, t, ',') || !std::getline(ss, n, ',') || !std::getline(ss, e, ',')) {
      throw std::runtime_error(fmt::format("{}:{}: malformed row", file.string(), line_no));
    }
    try {
      track.emplace_back(std::stod(n), std::stod(e));
    } catch (const std::exception&) {
      throw std::runtime_error(fmt::format("{}:{}: malformed row", file.string(), line_no));
    }
  }
  return track;
}

/// For every truth cell, the index of the map cell holding its centre, or -1 outside the map.
std::vector<std::int64_t> truth_to_map(const RasterGeometry& truth, const RasterGeometry& map) {
  std::vector<std::int64_t> idx(static_cast<std::size_t>(truth.width) * static_cast<std::size_t>(truth.height), -1);
  for (int iy = 0; iy < truth.height; ++iy) {
    for (int ix = 0; ix < truth.width; ++ix) {
      auto c = map.cell_of(truth.centre_northing(ix), truth.centre_easting(iy));
      if (c) idx[static_cast<std::size_t>(iy) * static_cast<std::size_t>(truth.width) + static_cast<std::size_t>(ix)] =
                 static_cast<std::int64_t>(c->iy) * map.width + c->ix;
    }
  }
  return idx;
}

/// Distance [truth cells] from every cell to the nearest non-zero cell of `mask` (CV_8U).
cv::Mat distance_to(const cv::Mat& mask) {
  cv::Mat inverted = mask == 0;  // distanceTransform measures the distance to the nearest zero
  cv::Mat dist;
  cv::distanceTransform(inverted, dist, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  return dist;
}

double ratio(std::uint64_t a, std::uint64_t b) { return b == 0 ? 0.0 : static_cast<double>(a) / static_cast<double>(b); }

/// An obstacle of the unhit recall: static, and no simulated laser point hit it.
bool is_unhit(const ObstacleInfo& o) { return !o.dynamic && o.laser_hits == 0; }

struct TruthLayers {
  RasterGeometry geometry;
  cv::Mat labels;   // CV_8U
  cv::Mat ids;      // CV_16U
  cv::Mat seen;     // CV_16U, sensor frames that observed the cell
  cv::Mat seen_moving_ms;  // CV_16U, speed-scaled milliseconds in view (empty when not read)
  cv::Mat seen_vacated;    // CV_16U, frames that saw a moving-object cell after it emptied (empty: no file)
  cv::Mat surface;  // CV_8U, 1 on static surface cells
  cv::Mat unhit_surface;
  cv::Mat dist_static;   // to label 2
  cv::Mat dist_dynamic;  // to label 3
  cv::Mat dist_path_m;   // CV_32F, metres from the vehicle's path (empty without vehicle.csv)
  std::map<int, ObstacleInfo> obstacles;
  std::vector<std::pair<double, double>> vehicle;  // northing, easting
};

/// Metres from each truth cell's centre to the polyline through the vehicle's positions (to the
/// nearest cell it crosses); empty for an empty track.
cv::Mat distance_to_path(const RasterGeometry& g, const std::vector<std::pair<double, double>>& track, cv::Size size) {
  if (track.empty()) return {};
  cv::Mat path = cv::Mat::zeros(size, CV_8U);
  const auto pixel = [&g](const std::pair<double, double>& p) {  // column ix along northing, row iy along easting
    return cv::Point(static_cast<int>(std::floor((p.first - g.origin_northing_m) / g.resolution_m)),
                     static_cast<int>(std::floor((p.second - g.origin_easting_m) / g.resolution_m)));
  };
  cv::Point previous = pixel(track.front());
  for (const auto& p : track) {
    const cv::Point here = pixel(p);
    cv::line(path, previous, here, cv::Scalar(1), 1, cv::LINE_8);  // clipped to the raster
    previous = here;
  }
  if (cv::countNonZero(path) == 0) return {};  // the whole track outside the raster
  return distance_to(path) * g.resolution_m;
}

TruthLayers load_truth(const std::filesystem::path& dir, bool read_seen_moving) {
  TruthLayers t;
  t.geometry = output::read_geometry_json(dir / "truth_geometry.json");
  t.labels = read_png(dir / "truth_labels.png", CV_8U, t.geometry);
  t.ids = read_png(dir / "truth_obstacle_ids.png", CV_16U, t.geometry);
  t.seen = read_png(dir / "truth_seen_frames.png", CV_16U, t.geometry);
  if (read_seen_moving) {
    const std::filesystem::path f = dir / "truth_seen_moving_ms.png";
    if (!std::filesystem::exists(f)) {
      throw std::runtime_error(f.string() + ": missing (a simulated drive written before evigrid sim wrote it: "
                               "regenerate it, or set eval.min_seen_moving_s: 0 to score SA by frames alone)");
    }
    t.seen_moving_ms = read_png(f, CV_16U, t.geometry);
  }
  // Written since 2026-12-18; an older drive's truth is scored without it (dynamic_fo_unseen unknown).
  if (const std::filesystem::path f = dir / "truth_seen_vacated_frames.png"; std::filesystem::exists(f)) {
    t.seen_vacated = read_png(f, CV_16U, t.geometry);
  }
  t.obstacles = read_obstacles(dir / "obstacles.csv");
  const auto& obstacles = t.obstacles;
  t.vehicle = read_vehicle_track(dir / "vehicle.csv");
  cv::Mat free_mask = t.labels == kTruthFree;
  cv::Mat near_free;
  cv::dilate(free_mask, near_free, cv::Mat::ones(3, 3, CV_8U));
  t.surface = (t.labels == kTruthStatic) & near_free;
  t.unhit_surface = cv::Mat::zeros(t.labels.size(), CV_8U);
  for (int r = 0; r < t.labels.rows; ++r) {
    for (int c = 0; c < t.labels.cols; ++c) {
      if (!t.surface.at<std::uint8_t>(r, c)) continue;
      const auto it = obstacles.find(t.ids.at<std::uint16_t>(r, c));
      if (it != obstacles.end() && is_unhit(it->second)) {
        t.unhit_surface.at<std::uint8_t>(r, c) = 1;
      }
    }
  }
  t.dist_static = distance_to(t.labels == kTruthStatic);
  t.dist_dynamic = distance_to(t.labels == kTruthDynamic);
  t.dist_path_m = distance_to_path(t.geometry, t.vehicle, t.labels.size());
  return t;
}

void paint(cv::Mat& img, int r, int c, ErrorColour k) { img.at<cv::Vec3b>(r, c) = cv::Vec3b(k.b, k.g, k.r); }

/// Per unhit obstacle id: its surface cells recalled, and of them the ones a sensor saw while moving.
struct UnhitRecalled {
  std::uint64_t all = 0, seen = 0;
};

/// `unhit_recalled` (optional): per obstacle id, its unhit surface cells recalled. `picture`
/// (optional, CV_8UC3 of the truth's size): the errors painted (kError* colours).
DetectionScore score_layer(const TruthLayers& t, const output::NpyArray& masses, const std::vector<std::int64_t>& map_of,
                           const cv::Mat& region, const EvalParams& p,
                           std::map<int, UnhitRecalled>* unhit_recalled = nullptr, cv::Mat* picture = nullptr) {
  const int rows = t.labels.rows;
  const int cols = t.labels.cols;
  cv::Mat predicted = cv::Mat::zeros(rows, cols, CV_8U);
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const std::int64_t m = map_of[static_cast<std::size_t>(r) * static_cast<std::size_t>(cols) + static_cast<std::size_t>(c)];
      if (m >= 0 && masses.data[static_cast<std::size_t>(m) * 4 + 2] >= p.occupied_threshold) {
        predicted.at<std::uint8_t>(r, c) = 1;
      }
    }
  }
  const cv::Mat dist_pred = distance_to(predicted);
  const double tol = p.tolerance_m / t.geometry.resolution_m;  // in truth cells
  DetectionScore s;
  if (!t.dist_path_m.empty()) {
    for (int b = 0; b < p.distance_bands; ++b) {
      DistanceBand band;
      band.from_m = b * p.distance_band_m;
      band.to_m = b + 1 < p.distance_bands ? (b + 1) * p.distance_band_m : -1.0;
      s.by_distance.push_back(band);
    }
  }
  // The band of a cell (by_distance non-empty).
  const auto band_of = [&](int r, int c) -> DistanceBand& {
    const double d = t.dist_path_m.at<float>(r, c);
    const auto b = static_cast<std::size_t>(std::min<double>(std::floor(d / p.distance_band_m), p.distance_bands - 1));
    return s.by_distance[b];
  };
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      if (!region.at<std::uint8_t>(r, c)) continue;
      if (picture != nullptr) {
        paint(*picture, r, c, t.labels.at<std::uint8_t>(r, c) == kTruthStatic ? kErrorStatic : kErrorRegion);
      }
      if (t.surface.at<std::uint8_t>(r, c)) {
        const bool hit = dist_pred.at<float>(r, c) <= tol;
        if (picture != nullptr && !hit) paint(*picture, r, c, kErrorMissed);
        ++s.surface_cells;
        s.recalled += hit ? 1 : 0;
        if (!s.by_distance.empty()) {
          DistanceBand& band = band_of(r, c);
          ++band.surface_cells;
          band.recalled += hit ? 1 : 0;
        }
        if (t.unhit_surface.at<std::uint8_t>(r, c)) {
          ++s.unhit_surface_cells;
          s.unhit_recalled += hit ? 1 : 0;
          if (unhit_recalled != nullptr && hit) {
            UnhitRecalled& u = (*unhit_recalled)[t.ids.at<std::uint16_t>(r, c)];
            ++u.all;
            if (!t.seen_moving_ms.empty() && t.seen_moving_ms.at<std::uint16_t>(r, c) > 0) ++u.seen;
          }
        }
      }
      if (predicted.at<std::uint8_t>(r, c)) {
        ++s.predicted;
        ErrorColour k = kErrorTruePositive;
        DistanceBand* band = s.by_distance.empty() ? nullptr : &band_of(r, c);
        if (t.dist_static.at<float>(r, c) <= tol) {
          ++s.true_positive;
          if (band != nullptr) ++band->true_positive;
        } else if (t.dist_dynamic.at<float>(r, c) <= tol) {
          ++s.trail;
          if (band != nullptr) ++band->trail;
          k = kErrorTrail;
        } else {
          ++s.false_positive;
          if (band != nullptr) ++band->false_positive;
          k = kErrorFalsePositive;
        }
        if (picture != nullptr) paint(*picture, r, c, k);
      }
    }
  }
  s.recall = ratio(s.recalled, s.surface_cells);
  s.precision = ratio(s.true_positive, s.true_positive + s.false_positive);
  s.unhit_recall = ratio(s.unhit_recalled, s.unhit_surface_cells);
  return s;
}

}  // namespace

EvalResult evaluate(const std::filesystem::path& out, const std::filesystem::path& truth_arg, const EvalParams& p,
                    const std::filesystem::path& errors_png) {
  const std::filesystem::path truth_dir =
      std::filesystem::exists(truth_arg / "ground_truth" / "truth_geometry.json") ? truth_arg / "ground_truth" : truth_arg;
  const std::filesystem::path map_dir = out / "map";
  // The two folders the wrong way round, or a folder of something else: say which is which.
  if (!std::filesystem::exists(truth_dir / "truth_geometry.json")) {
    throw std::runtime_error(truth_arg.string() + ": no ground truth here (truth_geometry.json in it or in its "
                             "ground_truth/): --truth takes the folder evigrid sim wrote");
  }
  if (!std::filesystem::exists(map_dir / "geometry.json")) {
    throw std::runtime_error(out.string() + ": no map here (map/geometry.json): evigrid eval scores the --out folder "
                             "of evigrid replay or run");
  }
  TruthLayers t = load_truth(truth_dir, p.min_seen_moving_s > 0.0);
  const RasterGeometry mg = output::read_geometry_json(map_dir / "geometry.json");
  const output::NpyArray fused = read_masses(map_dir / "fused.npy", mg);
  const output::NpyArray laser = read_masses(map_dir / "laser.npy", mg);
  const output::NpyArray stereo = read_masses(map_dir / "stereo.npy", mg);
  const cv::Mat states = read_png(map_dir / "lifelong.png", CV_8U, mg);

  const auto map_of = truth_to_map(t.geometry, mg);
  const int rows = t.labels.rows;
  const int cols = t.labels.cols;
  cv::Mat region = cv::Mat::zeros(rows, cols, CV_8U);
  EvalResult r;
  r.truth_resolution_m = t.geometry.resolution_m;
  r.map_resolution_m = mg.resolution_m;
  for (int y = 0; y < rows; ++y) {
    for (int x = 0; x < cols; ++x) {
      const std::int64_t m = map_of[static_cast<std::size_t>(y) * static_cast<std::size_t>(cols) + static_cast<std::size_t>(x)];
      // Every cell a simulated sensor observed is scored, whatever the evaluated map made of it: a
      // map that observes less must not score better (a recall over only what the fused map
      // observed rose with every change that left far cells vacuous). A cell outside the map's
      // raster is vacuous there.
      if (t.labels.at<std::uint8_t>(y, x) == 0) continue;
      region.at<std::uint8_t>(y, x) = 1;
      ++r.region_cells;
      if (m >= 0 && fused.data[static_cast<std::size_t>(m) * 4 + 3] < p.observed_threshold) ++r.fused_observed_cells;
    }
  }
  // Unhit-obstacle surface cells within tolerance of an obstacle the laser did hit, static or moving,
  // are not scored as unhit (r.unhit_near_hit): a prediction there matches what the laser hit as
  // well, so it cannot tell whether a sensor saw the unhit obstacle (the gate arm's cells beside the
  // post the laser hit, and over the lane where the laser hit the oncoming car passing under it).
  // As the moving-object cells within tolerance of static structure are left out of DA.
  const double tol = p.tolerance_m / t.geometry.resolution_m;  // in truth cells, for the blocks below
  std::map<int, std::uint64_t> near_hit_of;
  {
    cv::Mat laser_hit = cv::Mat::zeros(rows, cols, CV_8U);  // cells of obstacles the laser hit (or unlisted)
    for (int y = 0; y < rows; ++y) {
      for (int x = 0; x < cols; ++x) {
        const std::uint8_t label = t.labels.at<std::uint8_t>(y, x);
        if (label != kTruthStatic && label != kTruthDynamic) continue;
        const auto it = t.obstacles.find(t.ids.at<std::uint16_t>(y, x));
        if (it == t.obstacles.end() || it->second.laser_hits > 0) laser_hit.at<std::uint8_t>(y, x) = 1;
      }
    }
    const cv::Mat dist_hit = distance_to(laser_hit);
    for (int y = 0; y < rows; ++y) {
      for (int x = 0; x < cols; ++x) {
        if (!t.unhit_surface.at<std::uint8_t>(y, x) || dist_hit.at<float>(y, x) > tol) continue;
        t.unhit_surface.at<std::uint8_t>(y, x) = 0;
        if (region.at<std::uint8_t>(y, x)) {
          ++r.unhit_near_hit;
          ++near_hit_of[t.ids.at<std::uint16_t>(y, x)];
        }
      }
    }
  }
  std::map<int, UnhitRecalled> laser_unhit, stereo_unhit, fused_unhit;
  r.laser = score_layer(t, laser, map_of, region, p, &laser_unhit);
  r.stereo = score_layer(t, stereo, map_of, region, p, &stereo_unhit);
  cv::Mat picture;
  if (!errors_png.empty()) picture = cv::Mat(rows, cols, CV_8UC3, cv::Scalar(kErrorOutside.b, kErrorOutside.g, kErrorOutside.r));
  r.fused = score_layer(t, fused, map_of, region, p, &fused_unhit, errors_png.empty() ? nullptr : &picture);
  if (!errors_png.empty()) {
    cv::Mat north_up;  // as map_lifelong.png: north up, east right
    cv::rotate(picture, north_up, cv::ROTATE_90_COUNTERCLOCKWISE);
    if (!cv::imwrite(errors_png.string(), north_up)) {
      throw std::runtime_error(errors_png.string() + ": cannot write the error picture");
    }
  }
  {
    std::map<int, UnhitObstacleScore> per;
    for (int y = 0; y < rows; ++y) {
      for (int x = 0; x < cols; ++x) {
        if (!region.at<std::uint8_t>(y, x) || !t.unhit_surface.at<std::uint8_t>(y, x)) continue;
        const int id = t.ids.at<std::uint16_t>(y, x);
        UnhitObstacleScore& o = per[id];
        o.id = id;
        ++o.surface_cells;
        if (!t.seen_moving_ms.empty() && t.seen_moving_ms.at<std::uint16_t>(y, x) > 0) ++o.seen_surface_cells;
        const double n = t.geometry.centre_northing(x), e = t.geometry.centre_easting(y);
        for (const auto& [vn, ve] : t.vehicle) {
          const double d = std::hypot(vn - n, ve - e);
          if (o.closest_m < 0.0 || d < o.closest_m) o.closest_m = d;
        }
      }
    }
    for (const auto& [id, n] : near_hit_of) {
      per[id].id = id;
      per[id].near_hit_cells = n;
    }
    for (auto& [id, o] : per) {
      const auto it = t.obstacles.find(id);
      o.cls = it != t.obstacles.end() ? it->second.cls : "";
      o.seen_known = !t.seen_moving_ms.empty();
      o.laser_recalled = laser_unhit[id].all;
      o.stereo_recalled = stereo_unhit[id].all;
      o.fused_recalled = fused_unhit[id].all;
      o.laser_recalled_seen = laser_unhit[id].seen;
      o.stereo_recalled_seen = stereo_unhit[id].seen;
      o.fused_recalled_seen = fused_unhit[id].seen;
      r.unhit_obstacles.push_back(o);
      if (o.closest_m >= 0.0 && o.closest_m <= p.unhit_near_m) {
        for (auto [score, recalled] : {std::pair{&r.laser, o.laser_recalled}, std::pair{&r.stereo, o.stereo_recalled},
                                       std::pair{&r.fused, o.fused_recalled}}) {
          score->unhit_near_surface_cells += o.surface_cells;
          score->unhit_near_recalled += recalled;
        }
      }
    }
    for (DetectionScore* score : {&r.laser, &r.stereo, &r.fused}) {
      score->unhit_near_recall = ratio(score->unhit_near_recalled, score->unhit_near_surface_cells);
    }
  }

  LifelongScore& l = r.lifelong;
  for (int y = 0; y < rows; ++y) {
    for (int x = 0; x < cols; ++x) {
      if (!region.at<std::uint8_t>(y, x)) continue;
      const std::int64_t m = map_of[static_cast<std::size_t>(y) * static_cast<std::size_t>(cols) + static_cast<std::size_t>(x)];
      const std::uint8_t state = m >= 0 ? states.data[m] : 0;  // outside the raster: U
      if (state < 5) ++l.state_counts[state];
      const std::uint8_t label = t.labels.at<std::uint8_t>(y, x);
      const bool long_enough =
          t.seen.at<std::uint16_t>(y, x) >= p.min_seen_frames &&
          (t.seen_moving_ms.empty() || t.seen_moving_ms.at<std::uint16_t>(y, x) >= 1000.0 * p.min_seen_moving_s);
      if (t.surface.at<std::uint8_t>(y, x) && long_enough) {  // held occupied or not
        ++l.static_seen_cells;
        l.static_seen_fo += state == kStateFo ? 1 : 0;
      }
      if (m >= 0 && t.surface.at<std::uint8_t>(y, x) &&
          fused.data[static_cast<std::size_t>(m) * 4 + 2] >= p.occupied_threshold) {
        if (long_enough) {
          ++l.static_cells;
          l.static_fo += state == kStateFo ? 1 : 0;
        } else {
          ++l.static_cells_short;
        }
      }
      if (label == kTruthDynamic) {
        if (t.dist_static.at<float>(y, x) <= tol) {
          ++l.dynamic_near_static;
        } else {
          ++l.dynamic_cells;
          if (state == kStateFo) {
            ++l.dynamic_fo;
            if (!t.seen_vacated.empty() && t.seen_vacated.at<std::uint16_t>(y, x) < p.min_seen_vacated_frames) {
              ++l.dynamic_fo_unseen;
            }
          }
        }
      }
    }
  }
  l.vacated_known = !t.seen_vacated.empty();
  l.sa = ratio(l.static_fo, l.static_cells);
  l.sa_seen = ratio(l.static_seen_fo, l.static_seen_cells);
  l.da = l.dynamic_cells == 0 ? 1.0 : ratio(l.dynamic_cells - l.dynamic_fo, l.dynamic_cells);
  l.aa = std::sqrt(l.sa * l.da);
  r.specificity = score_specificity(out / "metrics.csv");
  return r;
}

namespace {
/// A ratio for the tables, in percent; "-" when nothing was there to score.
std::string percent(double value, std::uint64_t denominator) {
  return denominator == 0 ? std::string("-") : fmt::format("{:.1f}%", 100 * value);
}
}  // namespace

std::string compare_table(const EvalResult& baseline, const EvalResult& run, const EvalParams& params) {
  std::string t = fmt::format("{:<50} {:>10} {:>10} {:>9}\n", "figure", "baseline", "this run", "change");
  // A ratio in percent with its change in points; "-" where there was nothing to score.
  const auto ratio_row = [&t](const std::string& name, double a, std::uint64_t a_den, double b, std::uint64_t b_den) {
    const std::string change = a_den == 0 || b_den == 0 ? std::string("-") : fmt::format("{:+.1f}", 100 * (b - a));
    t += fmt::format("{:<50} {:>10} {:>10} {:>9}\n", name, percent(a, a_den), percent(b, b_den), change);
  };
  const auto count_row = [&t](const std::string& name, std::uint64_t a, std::uint64_t b) {
    t += fmt::format("{:<50} {:>10} {:>10} {:>+9}\n", name, a, b, static_cast<std::int64_t>(b) - static_cast<std::int64_t>(a));
  };
  for (const auto& [grid, a, b] : {std::tuple{"fused", &baseline.fused, &run.fused},
                                   std::tuple{"laser", &baseline.laser, &run.laser},
                                   std::tuple{"stereo", &baseline.stereo, &run.stereo}}) {
    const std::string g = grid;
    ratio_row(g + " precision", a->precision, a->true_positive + a->false_positive, b->precision,
              b->true_positive + b->false_positive);
    count_row(g + " false positives", a->false_positive, b->false_positive);
    ratio_row(g + " recall", a->recall, a->surface_cells, b->recall, b->surface_cells);
    ratio_row(g + " recall, obstacles no laser hit", a->unhit_recall, a->unhit_surface_cells, b->unhit_recall,
              b->unhit_surface_cells);
    ratio_row(fmt::format("{} recall, unhit obstacles within {:g} m", g, params.unhit_near_m), a->unhit_near_recall,
              a->unhit_near_surface_cells, b->unhit_near_recall, b->unhit_near_surface_cells);
  }
  const LifelongScore& la = baseline.lifelong;
  const LifelongScore& lb = run.lifelong;
  ratio_row("SA (static cells held occupied, seen long enough)", la.sa, la.static_cells, lb.sa, lb.static_cells);
  ratio_row("SA over every static cell seen long enough", la.sa_seen, la.static_seen_cells, lb.sa_seen,
            lb.static_seen_cells);
  count_row("moving-object cells FO", la.dynamic_fo, lb.dynamic_fo);
  ratio_row("DA", la.da, la.dynamic_cells, lb.da, lb.dynamic_cells);
  if (baseline.specificity.present && run.specificity.present) {
    t += fmt::format("{:<50} {:>10} {:>10} {:>9}\n", "frames with fused specificity above both",
                     fmt::format("{}/{}", baseline.specificity.fused_above_both, baseline.specificity.frames),
                     fmt::format("{}/{}", run.specificity.fused_above_both, run.specificity.frames), "");
  }
  count_row("region cells the fused map observed", baseline.fused_observed_cells, run.fused_observed_cells);
  return t;
}

SpecificityScore score_specificity(const std::filesystem::path& file) {
  SpecificityScore s;
  CsvFile csv(file);
  if (!csv.present()) return s;
  s.present = true;
  const std::size_t c_frame = csv.column("frame");
  const std::size_t c_laser = csv.column("laser_specificity");
  const std::size_t c_stereo = csv.column("stereo_specificity");
  const std::size_t c_fused = csv.column("fused_specificity");
  std::vector<std::string> f;
  while (csv.next(f)) {
    double laser = 0.0;
    double stereo = 0.0;
    double fused = 0.0;
    std::int64_t frame = 0;
    try {
      frame = std::stoll(f[c_frame]);
      laser = std::stod(f[c_laser]);
      stereo = std::stod(f[c_stereo]);
      fused = std::stod(f[c_fused]);
    } catch (const std::exception&) {
      csv.fail("not a number in frame or a specificity column");
    }
    const double margin = fused - std::max(laser, stereo);
    if (s.frames == 0 || margin < s.min_margin) {
      s.min_margin = margin;
      s.min_margin_frame = frame;
    }
    ++s.frames;
    s.fused_above_both += margin > 0.0 ? 1 : 0;
  }
  return s;
}

namespace {
/// A ratio for the JSON: null when nothing was there to score (a 0 would read as a total failure).
std::string ratio_json(double value, std::uint64_t denominator) {
  return denominator == 0 ? std::string("null") : fmt::format("{:.6f}", value);
}

std::string bands_json(const std::vector<DistanceBand>& bands) {
  if (bands.empty()) return "null";
  std::string out = "[";
  for (const DistanceBand& b : bands) {
    out += fmt::format("{}{{\"from_m\": {}, \"to_m\": {}, \"surface_cells\": {}, \"recalled\": {}, \"true_positive\": {}, "
                       "\"false_positive\": {}, \"trail\": {}}}",
                       out.size() > 1 ? ", " : "", b.from_m, b.to_m < 0.0 ? std::string("null") : fmt::format("{}", b.to_m),
                       b.surface_cells, b.recalled, b.true_positive, b.false_positive, b.trail);
  }
  return out + "]";
}

std::string detection_json(const DetectionScore& s) {
  return fmt::format(
      "{{\"recall\": {}, \"precision\": {}, \"unhit_recall\": {}, \"surface_cells\": {}, \"recalled\": {}, "
      "\"predicted\": {}, \"true_positive\": {}, \"false_positive\": {}, \"trail\": {}, \"unhit_surface_cells\": {}, "
      "\"unhit_recalled\": {}, \"unhit_near_recall\": {}, \"unhit_near_surface_cells\": {}, "
      "\"unhit_near_recalled\": {}, \"by_distance\": {}}}",
      ratio_json(s.recall, s.surface_cells), ratio_json(s.precision, s.true_positive + s.false_positive),
      ratio_json(s.unhit_recall, s.unhit_surface_cells), s.surface_cells, s.recalled, s.predicted, s.true_positive,
      s.false_positive, s.trail, s.unhit_surface_cells, s.unhit_recalled,
      ratio_json(s.unhit_near_recall, s.unhit_near_surface_cells), s.unhit_near_surface_cells, s.unhit_near_recalled,
      bands_json(s.by_distance));
}
}  // namespace

namespace {
std::string unhit_json(const std::vector<UnhitObstacleScore>& v) {
  std::string out;
  for (const UnhitObstacleScore& o : v) {
    const auto seen = [&](std::uint64_t n) { return o.seen_known ? std::to_string(n) : std::string("null"); };
    out += fmt::format("{}\n    {{\"id\": {}, \"class\": \"{}\", \"surface_cells\": {}, \"laser_recalled\": {}, "
                       "\"stereo_recalled\": {}, \"fused_recalled\": {}, \"closest_m\": {:.2f}, "
                       "\"seen_surface_cells\": {}, \"laser_recalled_seen\": {}, \"stereo_recalled_seen\": {}, "
                       "\"fused_recalled_seen\": {}, \"near_hit_cells\": {}}}",
                       out.empty() ? "" : ",", o.id, o.cls, o.surface_cells, o.laser_recalled, o.stereo_recalled,
                       o.fused_recalled, o.closest_m, seen(o.seen_surface_cells), seen(o.laser_recalled_seen),
                       seen(o.stereo_recalled_seen), seen(o.fused_recalled_seen), o.near_hit_cells);
  }
  return out.empty() ? out : out + "\n  ";
}
}  // namespace

std::string to_json(const EvalResult& r, const EvalParams& p) {
  const LifelongScore& l = r.lifelong;
  return fmt::format(
      "{{\n  \"params\": {{\"occupied_threshold\": {}, \"observed_threshold\": {}, \"tolerance_m\": {}, "
      "\"min_seen_frames\": {}, \"min_seen_moving_s\": {}, \"unhit_near_m\": {}, \"min_seen_vacated_frames\": {}, "
      "\"distance_band_m\": {}, \"distance_bands\": {}}},\n"
      "  \"truth_resolution_m\": {}, \"map_resolution_m\": {}, \"region_cells\": {}, \"fused_observed_cells\": {}, "
      "\"unhit_near_hit\": {},\n"
      "  \"laser\": {},\n  \"stereo\": {},\n  \"fused\": {},\n"
      "  \"lifelong\": {{\"sa\": {}, \"da\": {}, \"aa\": {}, \"static_cells\": {}, \"static_fo\": {}, "
      "\"static_cells_short\": {}, \"sa_seen\": {}, \"static_seen_cells\": {}, \"static_seen_fo\": {}, "
      "\"dynamic_cells\": {}, \"dynamic_fo\": {}, \"dynamic_fo_unseen\": {}, "
      "\"dynamic_near_static\": {}, "
      "\"states\": {{\"U\": {}, \"CF\": {}, \"CU\": {}, \"CO\": {}, \"FO\": {}}}}},\n"
      "  \"unhit_obstacles\": [{}],\n"
      "  \"specificity\": {}\n}}\n",
      p.occupied_threshold, p.observed_threshold, p.tolerance_m, p.min_seen_frames, p.min_seen_moving_s, p.unhit_near_m,
      p.min_seen_vacated_frames, p.distance_band_m, p.distance_bands, r.truth_resolution_m,
      r.map_resolution_m, r.region_cells, r.fused_observed_cells, r.unhit_near_hit, detection_json(r.laser), detection_json(r.stereo), detection_json(r.fused),
      ratio_json(l.sa, l.static_cells), ratio_json(l.da, l.dynamic_cells),
      ratio_json(l.aa, std::min(l.static_cells, l.dynamic_cells)), l.static_cells, l.static_fo, l.static_cells_short,
      ratio_json(l.sa_seen, l.static_seen_cells), l.static_seen_cells, l.static_seen_fo, l.dynamic_cells, l.dynamic_fo,
      l.vacated_known ? fmt::format("{}", l.dynamic_fo_unseen) : std::string("null"), l.dynamic_near_static, l.state_counts[0], l.state_counts[1],
      l.state_counts[2], l.state_counts[3], l.state_counts[4], unhit_json(r.unhit_obstacles),
      r.specificity.present
          ? fmt::format("{{\"frames\": {}, \"fused_above_both\": {}, \"min_margin\": {:.6f}, \"min_margin_frame\": {}}}",
                        r.specificity.frames, r.specificity.fused_above_both, r.specificity.min_margin,
                        r.specificity.min_margin_frame)
          : std::string("null"));
}

std::string to_table(const EvalResult& r, const EvalParams& params) {
  std::string t = fmt::format("evaluated region: {} truth cells ({} m; map {} m), every cell a sensor observed; "
                              "the fused map observed {} of them\n",
                              r.region_cells, r.truth_resolution_m, r.map_resolution_m, r.fused_observed_cells);
  const std::string near = fmt::format("unhit<={:g}m", params.unhit_near_m);
  t += fmt::format("{:<8} {:>9} {:>10} {:>14} {:>14} {:>10} {:>8}\n", "grid", "recall", "precision", "recall(unhit)",
                   near, "predicted", "trail");
  auto row = [&](const char* name, const DetectionScore& s) {
    t += fmt::format("{:<8} {:>9} {:>10} {:>14} {:>14} {:>10} {:>8}\n", name, percent(s.recall, s.surface_cells),
                     percent(s.precision, s.true_positive + s.false_positive),
                     percent(s.unhit_recall, s.unhit_surface_cells),
                     percent(s.unhit_near_recall, s.unhit_near_surface_cells), s.predicted, s.trail);
  };
  row("laser", r.laser);
  row("stereo", r.stereo);
  row("fused", r.fused);
  for (const UnhitObstacleScore& o : r.unhit_obstacles) {
    t += fmt::format("  unhit obstacle {} ({}): {} surface cells, recalled laser {} stereo {} fused {}; vehicle came within {:.1f} m",
                     o.id, o.cls, o.surface_cells, o.laser_recalled, o.stereo_recalled, o.fused_recalled, o.closest_m);
    if (o.seen_known) {
      t += fmt::format("; seen while moving {}: laser {} stereo {} fused {}", o.seen_surface_cells, o.laser_recalled_seen,
                       o.stereo_recalled_seen, o.fused_recalled_seen);
    }
    if (o.near_hit_cells > 0) t += fmt::format("; {} more cells beside what the laser hit, not scored", o.near_hit_cells);
    t += '\n';
  }
  if (!r.fused.by_distance.empty()) {
    t += "fused grid by distance from the vehicle's path [m]:\n";
    std::string head = fmt::format("  {:<16}", "band");
    std::string prec = fmt::format("  {:<16}", "precision");
    std::string fp = fmt::format("  {:<16}", "false positives");
    std::string rec = fmt::format("  {:<16}", "recall");
    std::string surf = fmt::format("  {:<16}", "surface cells");
    for (const DistanceBand& b : r.fused.by_distance) {
      head += fmt::format(" {:>8}", b.to_m < 0.0 ? fmt::format("{:g}+", b.from_m) : fmt::format("{:g}-{:g}", b.from_m, b.to_m));
      prec += fmt::format(" {:>8}", percent(ratio(b.true_positive, b.true_positive + b.false_positive),
                                            b.true_positive + b.false_positive));
      fp += fmt::format(" {:>8}", b.false_positive);
      rec += fmt::format(" {:>8}", percent(ratio(b.recalled, b.surface_cells), b.surface_cells));
      surf += fmt::format(" {:>8}", b.surface_cells);
    }
    t += head + "\n" + prec + "\n" + fp + "\n" + rec + "\n" + surf + "\n";
  }
  const LifelongScore& l = r.lifelong;
  t += fmt::format("life-long: SA {} ({} of {} static cells seen long enough FO)  DA {} ({} of {} moving-object cells FO)  AA {}\n",
                   percent(l.sa, l.static_cells), l.static_fo, l.static_cells, percent(l.da, l.dynamic_cells),
                   l.dynamic_fo, l.dynamic_cells, percent(l.aa, std::min(l.static_cells, l.dynamic_cells)));
  if (l.vacated_known && l.dynamic_fo > 0) {
    t += fmt::format("  of the {} moving-object cells FO, {} were seen in fewer than {} sensor frames after the object left them\n",
                     l.dynamic_fo, l.dynamic_fo_unseen, params.min_seen_vacated_frames);
  }
  t += fmt::format("  SA over every static cell seen long enough, held occupied by the fused map or not: {} ({} of {} FO)\n",
                   percent(l.sa_seen, l.static_seen_cells), l.static_seen_fo, l.static_seen_cells);
  t += fmt::format("  not scored: {} static cells seen too briefly, {} moving-object cells within tolerance of static\n",
                   l.static_cells_short, l.dynamic_near_static);
  t += fmt::format("states in region: U {}  CF {}  CU {}  CO {}  FO {}\n", l.state_counts[0], l.state_counts[1],
                   l.state_counts[2], l.state_counts[3], l.state_counts[4]);
  const SpecificityScore& s = r.specificity;
  if (!s.present) {
    t += "specificity: no metrics.csv in the run's folder (output.metrics off?)\n";
  } else {
    t += fmt::format("specificity (mean over all cells): fused above laser-only and stereo-only in {} of {} frames; "
                     "smallest margin {:+.6f} at frame {}\n",
                     s.fused_above_both, s.frames, s.min_margin, s.min_margin_frame);
  }
  return t;
}

}  // namespace evigrid::eval
