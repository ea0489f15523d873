// Config section `sim`: every key reaches its field, bad values name the key, and every knob
// changes what the simulator produces.
#include <cmath>
#include <filesystem>
#include <string>

#include <unistd.h>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "tools/config/config.hpp"
#include "tools/config/sections.hpp"
#include "tools/sim/render.hpp"
#include "tools/sim/simulate.hpp"
#include "tools/sim/truth.hpp"

namespace evigrid::sim {
namespace {

namespace fs = std::filesystem;

SimOptions parse(const std::string& yaml) {
  config::ConfigNode root = config::parse_yaml(yaml, "test.yaml");
  SimOptions o;
  config::read_sim(root.child("sim"), o);
  return o;
}

TEST(SimConfig, EveryKeyReachesItsField) {
  const SimOptions o = parse(
      "sim:\n  scenario: wall\n  seed: 42\n  duration_s: 2.5\n  image_width: 640\n  image_height: 480\n"
      "  truth_resolution_m: 0.1\n  range_noise_m: 0.05\n  dropout: 0.1\n  image_noise: 3.5\n  png_compression: 6\n");
  EXPECT_EQ(o.scenario, "wall");
  EXPECT_EQ(o.seed, 42U);
  EXPECT_DOUBLE_EQ(o.duration_s, 2.5);
  EXPECT_EQ(o.image_width, 640);
  EXPECT_EQ(o.image_height, 480);
  EXPECT_DOUBLE_EQ(o.truth_resolution_m, 0.1);
  EXPECT_DOUBLE_EQ(o.range_noise_m, 0.05);
  EXPECT_DOUBLE_EQ(o.dropout, 0.1);
  EXPECT_DOUBLE_EQ(o.image_noise, 3.5);
  EXPECT_EQ(o.png_compression, 6);
}

TEST(SimConfig, BadValuesNameTheKey) {
  const auto fails_with = [](const std::string& yaml, const std::string& key) {
    try {
      parse(yaml);
    } catch (const config::ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("test.yaml"), std::string::npos) << e.what();
      return;
    }
    ADD_FAILURE() << "accepted: " << yaml;
  };
  fails_with("sim:\n  scenario: moon\n", "scenario");
  fails_with("sim:\n  dropout: 1.5\n", "dropout");
  fails_with("sim:\n  image_width: 10\n", "image_width");
  fails_with("sim:\n  png_compression: 12\n", "png_compression");
  fails_with("sim:\n  duration: 3\n", "duration");
}

TEST(SimKnobs, ScenarioSeedAndDurationShapeTheScene) {
  SimOptions o;
  const Scene urban = scene_from_options(o);
  o.scenario = "wall";
  const Scene wall = scene_from_options(o);
  EXPECT_GT(urban.objects.size(), 50U);  // 88 with the default urban street
  EXPECT_EQ(wall.objects.size(), 1U);
  SimOptions a, b;
  b.seed = 2;
  const Scene sa = scene_from_options(a), sb = scene_from_options(b);
  bool differs = sa.objects.size() != sb.objects.size();
  for (std::size_t i = 0; !differs && i < sa.objects.size(); ++i) differs = sa.objects[i].pose.x_m != sb.objects[i].pose.x_m;
  EXPECT_TRUE(differs) << "the seed places buildings and parked cars";
  a.duration_s = 4.0;
  EXPECT_NEAR(scene_from_options(a).ego.t_s.back(), 4.0, 0.01);
  EXPECT_NEAR(sa.ego.t_s.back(), 35.0, 0.01);
}

TEST(SimKnobs, ImageSizeAndNoise) {
  SimOptions o;
  o.scenario = "wall";
  o.image_width = 160;
  o.image_height = 120;
  o.image_noise = 0.0;
  Scene s = scene_from_options(o);
  Rng r1(1), r2(2);
  StereoPair p1, p2;
  render_stereo(s, s.start, r1, p1, nullptr);
  render_stereo(s, s.start, r2, p2, nullptr);
  EXPECT_EQ(p1.left.cols, 160);
  EXPECT_EQ(p1.left.rows, 120);
  EXPECT_EQ(cv::norm(p1.left, p2.left, cv::NORM_L1), 0.0) << "no noise: the seed does not matter";
  o.image_noise = 4.0;
  s = scene_from_options(o);
  render_stereo(s, s.start, r1, p1, nullptr);
  render_stereo(s, s.start, r2, p2, nullptr);
  const double mean_abs = cv::norm(p1.left, p2.left, cv::NORM_L1) / (160.0 * 120.0);
  EXPECT_GT(mean_abs, 2.0);  // E|n1 - n2| = 2σ/√π ≈ 4.5 for σ = 4
}

TEST(SimKnobs, RangeNoiseAndDropout) {
  SimOptions o;
  o.scenario = "wall";
  auto spread = [](const Scene& s, std::size_t* n) {
    Rng rng(3);
    LaserScan scan = simulate_ldmrs(s, s.start, rng);
    *n = scan.points.size();
    const Pose3 vs = s.calib.ldmrs.pose();
    double sum = 0, sum2 = 0;
    for (const LaserPoint& p : scan.points) {
      const double x = (vs * Eigen::Vector3d(p.x_m, p.y_m, p.z_m)).x();
      sum += x;
      sum2 += x * x;
    }
    const double m = sum / static_cast<double>(*n);
    return std::sqrt(std::max(0.0, sum2 / static_cast<double>(*n) - m * m));
  };
  std::size_t n0 = 0, n1 = 0, n2 = 0;
  o.range_noise_m = 0.0;
  o.dropout = 0.0;
  const double s0 = spread(scene_from_options(o), &n0);
  o.range_noise_m = 0.1;
  o.dropout = 0.5;
  const double s1 = spread(scene_from_options(o), &n1);
  EXPECT_LT(s0, 0.01);
  EXPECT_GT(s1, 0.05);
  EXPECT_NEAR(static_cast<double>(n1) / static_cast<double>(n0), 0.5, 0.05);
  o.dropout = 1.0;
  spread(scene_from_options(o), &n2);
  EXPECT_EQ(n2, 0U);
}

TEST(SimKnobs, TruthResolutionAndPngCompression) {
  SimOptions o;
  o.scenario = "wall";
  o.truth_resolution_m = 0.2;
  const Scene a = scene_from_options(o);
  o.truth_resolution_m = 0.4;
  const Scene b = scene_from_options(o);
  // Half the cell size, twice the cells (± 1 for the rounding of the extent).
  EXPECT_NEAR(TruthAccumulator(a).width(), 2 * TruthAccumulator(b).width(), 1);
  o.duration_s = 0.05;
  o.image_width = 320;
  o.image_height = 240;
  const fs::path d0 = fs::temp_directory_path() / ("evigrid_sim_png0_" + std::to_string(::getpid()));
  const fs::path d9 = fs::temp_directory_path() / ("evigrid_sim_png9_" + std::to_string(::getpid()));
  fs::remove_all(d0);
  fs::remove_all(d9);
  const Scene s = scene_from_options(o);
  write_simulation(s, d0, 0);
  write_simulation(s, d9, 9);
  const auto size_of = [](const fs::path& d) {
    std::uintmax_t n = 0;
    for (const auto& e : fs::directory_iterator(d / "stereo/left")) n += e.file_size();
    return n;
  };
  EXPECT_GT(size_of(d0), size_of(d9));
  fs::remove_all(d0);
  fs::remove_all(d9);
}

}  // namespace
}  // namespace evigrid::sim
