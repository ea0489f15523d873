// OUT/map/ rasters and OUT/trajectory.csv (see map_writer.hpp).
#include "tools/output/map_writer.hpp"

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <vector>

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>

#include "tools/output/npy.hpp"

namespace evigrid::output {

namespace {

struct TileBox {
  std::int32_t tx0 = INT32_MAX, ty0 = INT32_MAX, tx1 = INT32_MIN, ty1 = INT32_MIN;
  void add(TileCoord c) {
    tx0 = std::min(tx0, c.tx);
    ty0 = std::min(ty0, c.ty);
    tx1 = std::max(tx1, c.tx);
    ty1 = std::max(ty1, c.ty);
  }
  [[nodiscard]] bool empty() const { return tx0 > tx1; }
};

TileBox tile_box(const GlobalMap& map, const LifelongLayer* lifelong) {
  TileBox b;
  map.for_each_tile([&](const MapTile& t) { b.add(t.coord); });
  if (lifelong != nullptr) lifelong->for_each_tile([&](const LifelongTile& t) { b.add(t.coord); });
  return b;
}

}  // namespace

std::string raster_too_large(const GlobalMap& map, const LifelongLayer* lifelong) {
  const TileBox b = tile_box(map, lifelong);
  if (b.empty()) return {};
  const std::int64_t T = map.params().tile_cells;
  const std::int64_t w = (std::int64_t{b.tx1} - b.tx0 + 1) * T;
  const std::int64_t h = (std::int64_t{b.ty1} - b.ty0 + 1) * T;
  if (w * h <= kMaxRasterCells) return {};
  const double km = map.params().resolution_m / 1000.0;
  return fmt::format("the map spans {} x {} cells ({:.1f} km x {:.1f} km), more than the {} cells a whole-map "
                     "raster may hold",
                     w, h, static_cast<double>(w) * km, static_cast<double>(h) * km, kMaxRasterCells);
}

RasterGeometry map_raster_geometry(const GlobalMap& map, const LifelongLayer* lifelong, const LocalOrigin& origin) {
  const TileBox b = tile_box(map, lifelong);
  const int T = map.params().tile_cells;
  const double res = map.params().resolution_m;
  RasterGeometry g;
  g.resolution_m = res;
  if (b.empty()) {
    g.origin_northing_m = origin.northing_m;
    g.origin_easting_m = origin.easting_m;
    return g;
  }
  g.origin_northing_m = origin.northing_m + static_cast<double>(b.tx0) * T * res;
  g.origin_easting_m = origin.easting_m + static_cast<double>(b.ty0) * T * res;
  g.width = (b.tx1 - b.tx0 + 1) * T;
  g.height = (b.ty1 - b.ty0 + 1) * T;
  return g;
}

void write_map(const std::filesystem::path& map_dir, const GlobalMap& map, const LifelongLayer& lifelong,
               const LifelongParams& lifelong_params, const LocalOrigin& origin) {
  if (const std::string why = raster_too_large(map, &lifelong); !why.empty()) {
    throw std::runtime_error(map_dir.string() + ": not written: " + why + " (the map is in map.evigmap)");
  }
  std::filesystem::create_directories(map_dir);
  const RasterGeometry g = map_raster_geometry(map, &lifelong, origin);
  const TileBox b = tile_box(map, &lifelong);
  const int T = map.params().tile_cells;
  const auto W = static_cast<std::size_t>(g.width);
  const auto H = static_cast<std::size_t>(g.height);
  write_geometry_json(map_dir / "geometry.json", g);

  // One layer at a time keeps the peak memory at one raster.
  std::vector<float> masses(W * H * 4);
  for (MapLayer layer : {MapLayer::kFused, MapLayer::kLaser, MapLayer::kStereo}) {
    for (std::size_t i = 0; i < W * H; ++i) {
      masses[4 * i + 0] = 0.0F;
      masses[4 * i + 1] = 0.0F;
      masses[4 * i + 2] = 0.0F;
      masses[4 * i + 3] = 1.0F;
    }
    map.for_each_tile([&](const MapTile& t) {
      const EvidenceGrid& grid = t.layer(layer);
      const std::size_t x0 = static_cast<std::size_t>(t.coord.tx - b.tx0) * static_cast<std::size_t>(T);
      const std::size_t y0 = static_cast<std::size_t>(t.coord.ty - b.ty0) * static_cast<std::size_t>(T);
      for (int ly = 0; ly < T; ++ly) {
        for (int lx = 0; lx < T; ++lx) {
          const Bba m = grid.at(CellIndex{lx, ly});
          float* out = &masses[4 * ((y0 + static_cast<std::size_t>(ly)) * W + x0 + static_cast<std::size_t>(lx))];
          out[0] = m.empty;
          out[1] = m.free;
          out[2] = m.occ;
          out[3] = m.omega;
        }
      }
    });
    const char* name = layer == MapLayer::kFused ? "fused.npy" : layer == MapLayer::kLaser ? "laser.npy" : "stereo.npy";
    write_npy(map_dir / name, masses, {H, W, 4});
  }
  masses = {};

  cv::Mat states(g.height, g.width, CV_8UC1, cv::Scalar(static_cast<int>(LifelongState::kU)));
  lifelong.for_each_tile([&](const LifelongTile& t) {
    const int x0 = (t.coord.tx - b.tx0) * T;
    const int y0 = (t.coord.ty - b.ty0) * T;
    for (int ly = 0; ly < T; ++ly) {
      for (int lx = 0; lx < T; ++lx) {
        const std::size_t idx = static_cast<std::size_t>(ly) * static_cast<std::size_t>(T) + static_cast<std::size_t>(lx);
        states.at<std::uint8_t>(y0 + ly, x0 + lx) =
            static_cast<std::uint8_t>(lifelong.effective_state(t, idx, lifelong_params));
      }
    }
  });
  std::vector<unsigned char> png;
  if (states.empty()) {
    states = cv::Mat(1, 1, CV_8UC1, cv::Scalar(0));  // PNG cannot be 0x0; geometry says 0x0
  }
  if (!cv::imencode(".png", states, png)) throw std::runtime_error((map_dir / "lifelong.png").string() + ": PNG encoding failed");
  write_file_atomic(map_dir / "lifelong.png", {reinterpret_cast<const char*>(png.data()), png.size()});
}

namespace {
/// The file, its folder made.
std::string trajectory_file(const std::filesystem::path& file) {
  if (file.has_parent_path()) std::filesystem::create_directories(file.parent_path());
  return file.string();
}
}  // namespace

TrajectoryWriter::TrajectoryWriter(const std::filesystem::path& file) : stream_(trajectory_file(file)) {
  line_.reserve(256);  // two rows of about 90 bytes: no allocation per frame
  stream_.write("t_us,stream,northing,easting,down,roll,pitch,yaw\n", failures_);
}

TrajectoryWriter::~TrajectoryWriter() = default;

namespace {
void write_row(std::string& line, Timestamp t, const char* stream, const Pose3& p, const LocalOrigin& o) {
  const Eigen::Matrix3d R = p.linear();
  // R = Rz(yaw)·Ry(pitch)·Rx(roll)
  const double yaw = std::atan2(R(1, 0), R(0, 0));
  const double pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  const double roll = std::atan2(R(2, 1), R(2, 2));
  append_printf(line, "%lld,%s,%.4f,%.4f,%.4f,%.6f,%.6f,%.6f\n", static_cast<long long>(to_micros(t)), stream,
               o.northing_m + p.translation().x(), o.easting_m + p.translation().y(), p.translation().z(), roll, pitch,
               yaw);
}
}  // namespace

void TrajectoryWriter::on_frame(const pipeline::FrameUnit& u) {
  const LocalOrigin o = u.origin.value_or(LocalOrigin{});
  // Frames in time order within the unit (both are in the map at the unit's place in the sequence).
  const bool laser_first = u.has_laser && (!u.has_stereo || u.laser_stamp <= u.stereo_stamp);
  line_.clear();
  if (laser_first) write_row(line_, u.laser_stamp, "laser", u.laser_pose, o);
  if (u.has_stereo) write_row(line_, u.stereo_stamp, "stereo", u.stereo_pose, o);
  if (u.has_laser && !laser_first) write_row(line_, u.laser_stamp, "laser", u.laser_pose, o);
  // A sink does not throw (the other sinks, the map save among them, must still finish): a failed
  // write is counted and the run fails at its end (MappingSession::finish).
  stream_.write(line_, failures_);
}

void TrajectoryWriter::on_finish() { stream_.close(failures_); }

}  // namespace evigrid::output
