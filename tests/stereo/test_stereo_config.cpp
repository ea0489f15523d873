// Config section `stereo`: values reach the struct, bad values name file, line and key.
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "tests/config/config_test_util.hpp"
#include "tools/config/config.hpp"

namespace evigrid::config {
namespace {

std::string error_of(const std::string& yaml) { return test::error_of(yaml, "s.yaml"); }
Config read(const std::string& yaml) { return test::read_yaml(yaml, "s.yaml"); }

TEST(StereoConfig, ValuesReachTheParams) {
  const Config c = read(
      "stereo:\n"
      "  camera:\n    width: 640\n    height: 480\n    f_px: 491.5\n    baseline_m: 0.12\n"
      "    nominal_height_m: 1.5\n    extrinsics: [0.5, 0.0, -0.2, 0.0, 0.05, 0.0]\n"
      "  image:\n    bayer_pattern: rggb\n    rectification: maps\n    scale: 1.0\n"
      "  disparity:\n    matcher: sgbm\n    num_disparities: 64\n    sgbm_block_size: 7\n"
      "  model:\n    min_height_m: 0.4\n    max_height_m: 2.5\n    udisp_max_disparity: 50\n"
      "    alpha_a: 0.5\n    confidence: 0.6\n    window_forward_cells: 9\n");
  const StereoParams& s = c.stereo;
  EXPECT_EQ(s.camera.width, 640);
  EXPECT_EQ(s.camera.height, 480);
  EXPECT_DOUBLE_EQ(s.camera.f_px, 491.5);
  EXPECT_DOUBLE_EQ(s.camera.baseline_m, 0.12);
  EXPECT_DOUBLE_EQ(s.camera.nominal_height_m, 1.5);
  EXPECT_NEAR(s.camera.camera_to_vehicle.translation().x(), 0.5, 1e-12);
  EXPECT_NEAR(s.camera.camera_to_vehicle.translation().z(), -0.2, 1e-12);
  EXPECT_EQ(s.image.pattern, BayerPattern::kRGGB);
  EXPECT_EQ(s.image.rectification, Rectification::kMaps);
  EXPECT_DOUBLE_EQ(s.image.scale, 1.0);
  EXPECT_EQ(s.disparity.matcher, MatcherKind::kSemiGlobal);
  EXPECT_EQ(s.disparity.num_disparities, 64);
  EXPECT_EQ(s.disparity.sgbm_block_size, 7);
  EXPECT_DOUBLE_EQ(s.model.min_height_m, 0.4);
  EXPECT_DOUBLE_EQ(s.model.max_height_m, 2.5);
  EXPECT_EQ(s.model.udisp_max_disparity, 50);
  EXPECT_DOUBLE_EQ(s.model.alpha_a, 0.5);
  EXPECT_DOUBLE_EQ(s.model.confidence, 0.6);
  EXPECT_EQ(s.model.window_forward_cells, 9);
}

TEST(StereoConfig, AbsentSectionKeepsTheSeedDefaults) {
  const StereoParams s = read("general:\n  threads: 1\n").stereo;
  EXPECT_EQ(s.disparity.matcher, MatcherKind::kBlockMatching);
  EXPECT_EQ(s.disparity.num_disparities, 32);
  EXPECT_EQ(s.disparity.block_size, 15);
  EXPECT_DOUBLE_EQ(s.image.scale, 0.5);
  EXPECT_DOUBLE_EQ(s.model.sigma_u_px, 20.0);
  EXPECT_DOUBLE_EQ(s.model.sigma_d_px, 0.5);
  EXPECT_DOUBLE_EQ(s.model.alpha_a, 0.3);
  EXPECT_DOUBLE_EQ(s.model.confidence, 0.7);
  EXPECT_EQ(s.model.udisp_min_count, 11);
  EXPECT_DOUBLE_EQ(s.camera.baseline_m, 0.239983);
}

TEST(StereoConfig, MatcherChoosesTheBlockMatcher) {
  const auto matcher = [](const char* name) {
    return read(std::string("stereo:\n  disparity:\n    matcher: ") + name + "\n").stereo.disparity.matcher;
  };
  EXPECT_EQ(matcher("bm"), MatcherKind::kBlockMatching);  // evigrid's own
  EXPECT_EQ(matcher("opencv_bm"), MatcherKind::kOpenCvBlockMatching);
  EXPECT_EQ(matcher("sgbm"), MatcherKind::kSemiGlobal);
}

TEST(StereoConfig, BadValuesNameTheKey) {
  struct Case {
    const char* yaml;
    const char* key;
    const char* words;
  };
  const Case cases[] = {
      {"stereo:\n  disparity:\n    num_disparities: 40\n", "stereo.disparity.num_disparities", "multiple of 16"},
      {"stereo:\n  disparity:\n    block_size: 14\n", "stereo.disparity.block_size", "odd"},
      {"stereo:\n  disparity:\n    matcher: census\n", "stereo.disparity.matcher", "not one of"},
      {"stereo:\n  image:\n    bayer_pattern: gbbr\n", "stereo.image.bayer_pattern", "not one of"},
      {"stereo:\n  image:\n    scale: 2.0\n", "stereo.image.scale", "out of range"},
      {"stereo:\n  model:\n    min_height_m: 1.0\n    max_height_m: 0.5\n", "stereo.model.max_height_m", "exceed"},
      {"stereo:\n  model:\n    udisp_max_disparity: 40\n", "stereo.model.udisp_max_disparity", "num_disparities"},
      {"stereo:\n  model:\n    window_lateral_cells: 4\n", "stereo.model.window_lateral_cells", "odd"},
      {"stereo:\n  model:\n    confidence: 1.5\n", "stereo.model.confidence", "out of range"},
      {"stereo:\n  camera:\n    extrinsics: [1, 2, 3]\n", "stereo.camera.extrinsics", "6 values"},
      {"stereo:\n  model:\n    sigma_u: 3\n", "stereo.model.sigma_u", ""},
  };
  for (const Case& c : cases) {
    const std::string e = error_of(c.yaml);
    EXPECT_NE(e.find("s.yaml:"), std::string::npos) << c.yaml << " -> " << e;
    EXPECT_NE(e.find(c.key), std::string::npos) << c.yaml << " -> " << e;
    EXPECT_NE(e.find(c.words), std::string::npos) << c.yaml << " -> " << e;
  }
}

/// A stereo calibration file (OpenCV FileStorage) for a 640 x 480 pair; `width` lets a test lie.
std::filesystem::path write_calibration(const std::string& name, int width = 640, bool with_t = true) {
  const auto dir = std::filesystem::temp_directory_path() / ("evigrid_stereo_config_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto file = dir / name;
  cv::FileStorage fs(file.string(), cv::FileStorage::WRITE);
  const cv::Mat k = (cv::Mat_<double>(3, 3) << 500, 0, 320, 0, 500, 240, 0, 0, 1);
  const cv::Mat d = (cv::Mat_<double>(1, 5) << -0.1, 0.01, 0, 0, 0);
  fs << "image_width" << width << "image_height" << 480 << "K1" << k << "D1" << d << "K2" << k << "D2" << d
     << "R" << cv::Mat::eye(3, 3, CV_64F);
  if (with_t) fs << "T" << (cv::Mat_<double>(3, 1) << -0.12, 0, 0);
  fs.release();
  return file;
}

std::string calib_yaml(const std::string& rectification, const std::string& file) {
  return "stereo:\n  camera:\n    width: 640\n    height: 480\n  image:\n    rectification: " + rectification +
         "\n    calibration: " + file + "\n";
}

TEST(StereoConfig, CalibrationFileIsReadAndChecked) {
  const std::string good = write_calibration("good.yaml").string();
  EXPECT_EQ(read(calib_yaml("maps", good)).stereo.image.calibration_path, good);
  EXPECT_TRUE(read("general:\n  threads: 1\n").stereo.image.calibration_path.empty());  // default: none

  struct Case {
    std::string yaml;
    std::string words;
  };
  const std::string no_t = write_calibration("no_t.yaml", 640, false).string();
  const Case cases[] = {
      {calib_yaml("none", good), "needs rectification: maps"},
      {calib_yaml("maps", "/nonexistent/calib.yaml"), "/nonexistent/calib.yaml: cannot open"},
      {calib_yaml("maps", no_t), no_t + ": T: missing"},
      {calib_yaml("maps", write_calibration("wide.yaml", 1280).string()), "differs from stereo.camera width x height"},
      {calib_yaml("maps", good) + "    lut_left: a.bin\n", "not both"},
  };
  for (const Case& c : cases) {
    const std::string e = error_of(c.yaml);
    EXPECT_NE(e.find("s.yaml:"), std::string::npos) << c.yaml << " -> " << e;
    EXPECT_NE(e.find("stereo.image.calibration"), std::string::npos) << c.yaml << " -> " << e;
    EXPECT_NE(e.find(c.words), std::string::npos) << c.yaml << " -> " << e;
  }
}

TEST(StereoConfig, DistortionLutsAreCheckedAtLoadNamingTheKeyAndAreOfTheConfigsFolder) {
  // Two RobotCar LUTs for a 64 x 32 pair (2·64·32 float64 each), written beside the config file.
  const auto dir = std::filesystem::temp_directory_path() / ("evigrid_stereo_lut_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto lut = [&](const std::string& name, std::size_t values) {
    std::ofstream(dir / name, std::ios::binary) << std::string(values * sizeof(double), '\0');
    return (dir / name).string();
  };
  const std::string left = lut("left.bin", 2 * 64 * 32);
  const std::string right = lut("right.bin", 2 * 64 * 32);
  const std::string short_one = lut("short.bin", 2 * 64 * 32 - 1);
  const auto yaml = [](const std::string& rect, const std::string& l, const std::string& r) {
    std::string y = "stereo:\n  camera:\n    width: 64\n    height: 32\n  image:\n    rectification: " + rect + "\n";
    if (!l.empty()) y += "    lut_left: " + l + "\n";
    if (!r.empty()) y += "    lut_right: " + r + "\n";
    return y;
  };
  const std::string in_folder = (dir / "c.yaml").string();
  const auto read_in_folder = [&](const std::string& text) {
    ConfigNode root = parse_yaml(text, in_folder);
    Config cfg = default_config();
    read_config(root, cfg);
    return cfg;
  };
  const Config ok = read_in_folder(yaml("maps", "left.bin", "right.bin"));  // relative: beside c.yaml
  EXPECT_EQ(ok.stereo.image.lut_left_path, left);
  EXPECT_EQ(ok.stereo.image.lut_right_path, right);
  EXPECT_EQ(read_in_folder(yaml("maps", left, right)).stereo.image.lut_left_path, left);  // absolute as it is
  struct Case {
    std::string yaml;
    std::string key;
    std::string words;
  };
  const Case cases[] = {
      {yaml("none", left, right), "stereo.image.lut_left", "needs rectification: maps"},
      {yaml("maps", left, ""), "stereo.image.lut_right", "missing: lut_left is set"},
      {yaml("maps", "", right), "stereo.image.lut_left", "missing: lut_right is set"},
      {yaml("maps", left, (dir / "absent.bin").string()), "stereo.image.lut_right",
       (dir / "absent.bin").string() + ": cannot read the distortion LUT"},
      {yaml("maps", short_one, right), "stereo.image.lut_left",
       short_one + ": 32760 bytes; a distortion LUT of stereo.camera width x height = 64 x 32 holds 2 x 64 x 32 "
                   "float64 values, 32768 bytes"},
  };
  for (const Case& c : cases) {
    std::string e;
    try {
      (void)read_in_folder(c.yaml);
    } catch (const ConfigError& err) {
      e = err.what();
    }
    EXPECT_NE(e.find("c.yaml:"), std::string::npos) << c.yaml << " -> " << e;
    EXPECT_NE(e.find(c.key), std::string::npos) << c.yaml << " -> " << e;
    EXPECT_NE(e.find(c.words), std::string::npos) << c.yaml << " -> " << e;
  }
  std::filesystem::remove_all(dir);
}

TEST(StereoConfig, ARelativeCalibrationIsOfTheConfigsFolderAndOneGivenBySetOfTheWorkingFolder) {
  // The file's value: beside the config file (a calibration kept with it), wherever evigrid runs.
  const std::filesystem::path good = write_calibration("beside.yaml");
  const std::string in_folder = (good.parent_path() / "c.yaml").string();
  ConfigNode root = parse_yaml(calib_yaml("maps", "beside.yaml"), in_folder);
  Config cfg = default_config();
  read_config(root, cfg);
  EXPECT_EQ(cfg.stereo.image.calibration_path, good.string());
  // A --set value: as any path on the command line, of the working folder (the same file, named
  // relative to it: nothing is written there).
  const std::string here = std::filesystem::relative(good, std::filesystem::current_path()).string();
  ASSERT_TRUE(std::filesystem::path(here).is_relative()) << here;
  ConfigNode set = parse_yaml(calib_yaml("maps", "beside.yaml"), in_folder,
                              {parse_override("stereo.image.calibration=" + here)});
  Config from_set = default_config();
  read_config(set, from_set);
  EXPECT_EQ(from_set.stereo.image.calibration_path, here);
  // And an error in it (a file that is not there) names the argument.
  const std::string absent = here + ".absent";
  const std::string e = [&] {
    try {
      ConfigNode missing = parse_yaml(calib_yaml("maps", "beside.yaml"), in_folder,
                                      {parse_override("stereo.image.calibration=" + absent)});
      Config c = default_config();
      read_config(missing, c);
    } catch (const ConfigError& err) {
      return std::string(err.what());
    }
    return std::string();
  }();
  EXPECT_NE(e.find("--set stereo.image.calibration=" + absent + ":"), std::string::npos) << e;
  EXPECT_NE(e.find(absent + ": cannot open"), std::string::npos) << e;
}

}  // namespace
}  // namespace evigrid::config
