// Test doubles for the pipeline tests: a pose source interpolating INS fixes linearly (the real
// one is helper B's PoseTrack behind pipeline/core_stages.hpp), simple deterministic stages
// and a synthetic time-ordered log publisher.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>
#include <mutex>
#include <optional>
#include <vector>

#include <opencv2/core.hpp>

#include "evigrid/publisher.hpp"
#include "pipeline/pose_source.hpp"
#include "pipeline/sink.hpp"
#include "pipeline/stages.hpp"

namespace evigrid::pipeline::test {

/// Position x = northing, interpolated linearly between fixes; yaw likewise. No gap limit.
class LinearPoses final : public PoseSource {
 public:
  void add(const InsPose& ins) override { fixes_.push_back(ins); }
  [[nodiscard]] Result query(Timestamp t) const override {
    if (fixes_.empty() || t < fixes_.front().stamp) {
      return finished_ || !fixes_.empty() ? Result{Status::kNone, {}} : Result{Status::kPending, {}};
    }
    if (t > fixes_.back().stamp) return Result{finished_ ? Status::kNone : Status::kPending, {}};
    std::size_t k = 1;
    while (k < fixes_.size() && fixes_[k].stamp < t) ++k;
    const InsPose& a = fixes_[k == fixes_.size() ? k - 1 : k - 1];
    const InsPose& b = fixes_[k == fixes_.size() ? k - 1 : k];
    const double span = static_cast<double>((b.stamp - a.stamp).count());
    const double f = span > 0 ? static_cast<double>((t - a.stamp).count()) / span : 0.0;
    const double x = a.northing_m + f * (b.northing_m - a.northing_m);
    const double y = a.easting_m + f * (b.easting_m - a.easting_m);
    const double yaw = a.yaw_rad + f * (b.yaw_rad - a.yaw_rad);
    return Result{Status::kReady, pose_from_xyzrpy(x, y, 0.0, 0.0, 0.0, yaw)};
  }
  void finish() override { finished_ = true; }
  [[nodiscard]] std::optional<LocalOrigin> origin() const override { return LocalOrigin{}; }

 private:
  std::vector<InsPose> fixes_;
  bool finished_ = false;
};

/// LG: m(O) = 0.6 in the cell of each point (scanner frame -> grid frame), m(F) = 0.3 in front.
class PointLaser final : public LaserGridStage {
 public:
  void build(const LaserScan& scan, const Pose3& scanner, EvidenceGrid& lg) const override {
    for (const LaserPoint& p : scan.points) {
      const Eigen::Vector3d v = scanner * Eigen::Vector3d(p.x_m, p.y_m, p.z_m);
      if (auto c = lg.geometry().cell_of(v.x(), v.y())) lg.set(*c, Bba{0.0F, 0.0F, 0.6F, 0.4F});
      if (auto c = lg.geometry().cell_of(v.x() * 0.5, v.y() * 0.5)) lg.set(*c, Bba{0.0F, 0.3F, 0.0F, 0.7F});
    }
  }
};

/// SG: the mean grey value of the left image selects a row of occupied cells.
class MeanStereo final : public StereoGridStage {
  struct Scratch final : StereoScratch {
    double mean = 0.0;
  };

 public:
  [[nodiscard]] std::unique_ptr<StereoScratch> make_scratch() const override { return std::make_unique<Scratch>(); }
  void prepare(const StereoPair& pair, StereoScratch& s) const override {
    static_cast<Scratch&>(s).mean = cv::mean(pair.left)[0];
  }
  void model(StereoScratch& s, EvidenceGrid& sg, std::span<float> /*hidden*/) const override {
    const int row = static_cast<int>(static_cast<Scratch&>(s).mean) % sg.geometry().height;
    for (int ix = 0; ix < sg.geometry().width; ix += 3) sg.set(CellIndex{ix, row}, Bba{0.0F, 0.0F, 0.5F, 0.5F});
  }
};

/// Dempster's rule per cell (scalar, for the tests only; the product uses helper A's kernel).
class PlainFusion final : public FusionStage {
 public:
  void fuse(const EvidenceGrid* lg, const EvidenceGrid* sg, std::span<const float> /*sg_hidden*/, EvidenceGrid& sgd,
            EvidenceGrid& fg, std::span<float> conflict, std::span<float> /*fused_hidden*/) const override {
    (void)sgd;
    for (std::size_t i = 0; i < fg.cells(); ++i) {
      const Bba a = lg ? lg->at(i) : kVacuous;
      const Bba b = sg ? sg->at(i) : kVacuous;
      const float f = a.free * b.free + a.free * b.omega + a.omega * b.free;
      const float o = a.occ * b.occ + a.occ * b.omega + a.omega * b.occ;
      const float w = a.omega * b.omega;
      const float k = a.free * b.occ + a.occ * b.free;
      const float n = 1.0F - k;
      fg.set(i, n > 0 ? Bba{0.0F, f / n, o / n, w / n} : Bba{1.0F, 0.0F, 0.0F, 0.0F});
      conflict[i] = k;
    }
  }
};

/// A dense world grid of summed m(O) (order-sensitive float sums: any reordering shows).
class SumMap final : public MapStage {
 public:
  explicit SumMap(int cells = 256, double res = 0.5) : n_(cells), res_(res), world_(static_cast<std::size_t>(cells * cells), 0.0F) {}
  void merge(const FrameUnit& u) override {
    const Pose2 p = to_pose2(u.reference_pose);
    const GridGeometry& g = u.fused_grid.geometry();
    for (int iy = 0; iy < g.height; ++iy) {
      for (int ix = 0; ix < g.width; ++ix) {
        const float m = u.fused_grid.at(CellIndex{ix, iy}).occ;
        if (m == 0.0F) continue;
        const double x = g.centre_x(ix), y = g.centre_y(iy);
        const double wx = p.x_m + std::cos(p.yaw_rad) * x - std::sin(p.yaw_rad) * y;
        const double wy = p.y_m + std::sin(p.yaw_rad) * x + std::cos(p.yaw_rad) * y;
        const auto cx = static_cast<long>(std::floor(wx / res_)) + n_ / 2;
        const auto cy = static_cast<long>(std::floor(wy / res_)) + n_ / 2;
        if (cx < 0 || cy < 0 || cx >= n_ || cy >= n_) continue;
        float& w = world_[static_cast<std::size_t>(cy * n_ + cx)];
        w = w * 0.9F + m;
      }
    }
    order.push_back(u.seq);
    stamps.push_back(to_micros(u.reference_stamp));
  }
  void lifelong(const FrameUnit&) override { ++lifelong_calls; }
  [[nodiscard]] const std::vector<float>& world() const { return world_; }
  std::vector<std::uint64_t> order;
  std::vector<std::int64_t> stamps;
  std::uint64_t lifelong_calls = 0;

 private:
  long n_;
  double res_;
  std::vector<float> world_;
};

struct SynthLog {
  double duration_s = 4.0;
  double speed_mps = 5.0;
  double yaw_rate = 0.05;
  int laser_points = 200;
};

/// Publishes INS (50 Hz), laser (12.5 Hz) and stereo (16 Hz) strictly time-ordered, like the
/// replay driver. Returns false when a publisher said shutdown (acquire() == nullptr).
inline bool publish_synth_log(const SensorPublishers& pubs, const SynthLog& log, std::int64_t t0_us = 1'000'000'000) {
  const auto end = static_cast<std::int64_t>(log.duration_s * 1e6);
  std::int64_t t_ins = 0, t_las = 7'000, t_st = 3'000;  // sensors not synchronised
  std::uint64_t n_ins = 0, n_las = 0, n_st = 0;
  while (true) {
    const std::int64_t t = std::min({t_ins, t_las, t_st});
    if (t > end) return true;
    const double ts = static_cast<double>(t) * 1e-6;
    if (t == t_ins) {
      InsPose* m = pubs.ins->acquire();
      if (m == nullptr) return false;
      m->stamp = from_micros(t0_us + t);
      m->seq = n_ins++;
      m->northing_m = log.speed_mps * ts;
      m->easting_m = 0.5 * log.speed_mps * log.yaw_rate * ts * ts;
      m->yaw_rad = log.yaw_rate * ts;
      pubs.ins->publish(m);
      t_ins += 20'000;
    } else if (t == t_las) {
      LaserScan* m = pubs.laser->acquire();
      if (m == nullptr) return false;
      m->stamp = from_micros(t0_us + t);
      m->seq = n_las++;
      m->points.clear();
      for (int k = 0; k < log.laser_points; ++k) {
        const double a = -0.7 + 1.4 * k / log.laser_points;
        const double r = 8.0 + 3.0 * std::sin(3.0 * a + ts);
        m->points.push_back(LaserPoint{static_cast<float>(r * std::cos(a)), static_cast<float>(r * std::sin(a)), 0.0F});
      }
      pubs.laser->publish(m);
      t_las += 80'000;
    } else {
      StereoPair* m = pubs.stereo->acquire();
      if (m == nullptr) return false;
      m->stamp = from_micros(t0_us + t);
      m->seq = n_st++;
      m->left.setTo(static_cast<int>(n_st * 7 % 251));
      pubs.stereo->publish(m);
      t_st += 62'500;
    }
  }
}

}  // namespace evigrid::pipeline::test
