// Rectification of live cameras from an OpenCV stereo calibration (issue 5, item 2): a plane of
// bright dots seen by two distorted, mutually rotated cameras with a known calibration is
// rendered, rectified with the maps built from that calibration through ImagePreparer, and every
// dot must land on the same row in both images; a bad calibration file is refused with an error
// naming the file and the key.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "evigrid/stereo_prepare.hpp"
#include "tests/support/opencv_one_thread.hpp"

namespace evigrid {
namespace {

constexpr int kWidth = 640;
constexpr int kHeight = 480;
constexpr double kPlaneZ_m = 4.0;      // the dot plane, fronto-parallel to the left camera
constexpr double kDotSpacing_m = 0.5;  // ~65 px at 4 m: far more than any disparity or row error
constexpr double kDotSigma_m = 0.025;

/// A calibration with strong barrel distortion and a few degrees of relative rotation, so that
/// the raw images are clearly not row-aligned.
StereoCalibration test_calibration() {
  StereoCalibration c;
  c.width = kWidth;
  c.height = kHeight;
  c.k_left = (cv::Mat_<double>(3, 3) << 520.0, 0.0, 318.0, 0.0, 522.0, 243.0, 0.0, 0.0, 1.0);
  c.d_left = (cv::Mat_<double>(1, 5) << -0.28, 0.09, 0.001, -0.0008, 0.0);
  c.k_right = (cv::Mat_<double>(3, 3) << 515.0, 0.0, 326.0, 0.0, 517.0, 237.0, 0.0, 0.0, 1.0);
  c.d_right = (cv::Mat_<double>(1, 5) << -0.25, 0.07, -0.001, 0.0005, 0.0);
  const cv::Mat rvec = (cv::Mat_<double>(3, 1) << 0.012, -0.03, 0.02);  // [rad]
  cv::Rodrigues(rvec, c.r);
  c.t = (cv::Mat_<double>(3, 1) << -0.20, 0.006, 0.004);  // right camera 0.2 m to the right [m]
  return c;
}

/// Brightness of the dot plane at (x, y) [m] (left camera frame, on Z = kPlaneZ_m).
double plane_texture(double x, double y) {
  const double gx = std::round(x / kDotSpacing_m) * kDotSpacing_m;
  const double gy = std::round(y / kDotSpacing_m) * kDotSpacing_m;
  const double r2 = (x - gx) * (x - gx) + (y - gy) * (y - gy);
  return 30.0 + 200.0 * std::exp(-r2 / (2.0 * kDotSigma_m * kDotSigma_m));
}

/// The raw (distorted) image one camera sees: each pixel's ray (exact inverse of the distortion)
/// intersected with the plane. `r`, `t`: this camera from the left camera (identity for the left).
cv::Mat render(const cv::Mat& k, const cv::Mat& d, const cv::Mat& r, const cv::Mat& t) {
  std::vector<cv::Point2f> pixels;
  pixels.reserve(static_cast<std::size_t>(kWidth) * kHeight);
  for (int v = 0; v < kHeight; ++v) {
    for (int u = 0; u < kWidth; ++u) pixels.emplace_back(static_cast<float>(u), static_cast<float>(v));
  }
  std::vector<cv::Point2f> rays;
  cv::undistortPoints(pixels, rays, k, d, cv::noArray(), cv::noArray(),
                      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 100, 1e-12));
  const cv::Matx33d rt = cv::Matx33d(r).t();
  const cv::Vec3d centre = -(rt * cv::Vec3d(t));  // this camera's centre in the left frame
  cv::Mat img(kHeight, kWidth, CV_8UC1);
  for (int v = 0; v < kHeight; ++v) {
    for (int u = 0; u < kWidth; ++u) {
      const cv::Point2f& n = rays[static_cast<std::size_t>(v) * kWidth + u];
      const cv::Vec3d dir = rt * cv::Vec3d(n.x, n.y, 1.0);
      const double s = (kPlaneZ_m - centre[2]) / dir[2];
      const double val = plane_texture(centre[0] + s * dir[0], centre[1] + s * dir[1]);
      img.at<std::uint8_t>(v, u) = cv::saturate_cast<std::uint8_t>(val);
    }
  }
  return img;
}

/// Intensity-weighted centres of the bright dots, away from the image border.
std::vector<cv::Point2d> dots(const cv::Mat& img) {
  cv::Mat mask = img > 120;
  cv::Mat labels, stats, centroids;
  const int n = [&] {
    const test::OpenCvOnOneThread one_thread;
    return cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
  }();
  std::vector<double> sw(static_cast<std::size_t>(n), 0.0), su(sw), sv(sw);
  for (int v = 0; v < img.rows; ++v) {
    for (int u = 0; u < img.cols; ++u) {
      const int l = labels.at<int>(v, u);
      if (l == 0) continue;
      const double w = img.at<std::uint8_t>(v, u) - 120.0;
      sw[static_cast<std::size_t>(l)] += w;
      su[static_cast<std::size_t>(l)] += w * u;
      sv[static_cast<std::size_t>(l)] += w * v;
    }
  }
  std::vector<cv::Point2d> out;
  for (int l = 1; l < n; ++l) {
    const int x = stats.at<int>(l, cv::CC_STAT_LEFT);
    const int y = stats.at<int>(l, cv::CC_STAT_TOP);
    const int w = stats.at<int>(l, cv::CC_STAT_WIDTH);
    const int h = stats.at<int>(l, cv::CC_STAT_HEIGHT);
    if (stats.at<int>(l, cv::CC_STAT_AREA) < 12 || x <= 2 || y <= 2 || x + w >= img.cols - 2 || y + h >= img.rows - 2) {
      continue;  // cut by the border or by the black margin of the rectified view
    }
    const auto i = static_cast<std::size_t>(l);
    out.emplace_back(su[i] / sw[i], sv[i] / sw[i]);
  }
  return out;
}

struct RowErrors {
  int matched = 0;
  double max_abs_px = 0.0;
};

/// Pairs each left dot with the right dot nearest to where it should be (`disparity_px` to the
/// left); dots 65 px apart make the pairing unambiguous. The largest |row_left - row_right|.
RowErrors row_errors(const std::vector<cv::Point2d>& left, const std::vector<cv::Point2d>& right, double disparity_px) {
  RowErrors e;
  for (const cv::Point2d& l : left) {
    const cv::Point2d expect(l.x - disparity_px, l.y);
    const cv::Point2d* best = nullptr;
    double best_d = 25.0;  // [px]
    for (const cv::Point2d& r : right) {
      const double dist = cv::norm(r - expect);
      if (dist < best_d) {
        best_d = dist;
        best = &r;
      }
    }
    if (best == nullptr) continue;
    ++e.matched;
    e.max_abs_px = std::max(e.max_abs_px, std::abs(best->y - l.y));
  }
  return e;
}

std::filesystem::path temp_dir() {
  static const std::filesystem::path dir = [] {
    auto d = std::filesystem::temp_directory_path() / ("evigrid_rectify_" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

/// Writes `c` as OpenCV's stereo_calib sample would (optionally leaving out or changing a key).
std::filesystem::path write_calibration(const std::string& name, const StereoCalibration& c,
                                        const std::string& skip = "", bool m_names = false) {
  const std::filesystem::path file = temp_dir() / name;
  cv::FileStorage fs(file.string(), cv::FileStorage::WRITE);
  if (skip != "image_width") fs << "image_width" << c.width;
  if (skip != "image_height") fs << "image_height" << c.height;
  if (skip != "K1") fs << (m_names ? "M1" : "K1") << c.k_left;
  if (skip != "D1") fs << "D1" << c.d_left;
  if (skip != "K2") fs << (m_names ? "M2" : "K2") << c.k_right;
  if (skip != "D2") fs << "D2" << c.d_right;
  if (skip != "R") fs << "R" << c.r;
  if (skip != "T") fs << "T" << c.t;
  fs.release();
  return file;
}

std::string load_error(const std::filesystem::path& file) {
  try {
    (void)load_stereo_calibration(file);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(StereoRectification, CorrespondingDotsLandOnTheSameRow) {
  const StereoCalibration calib = test_calibration();
  const cv::Mat left_raw = render(calib.k_left, calib.d_left, cv::Mat::eye(3, 3, CV_64F), cv::Mat::zeros(3, 1, CV_64F));
  const cv::Mat right_raw = render(calib.k_right, calib.d_right, calib.r, calib.t);

  // The raw views are not row-aligned: the test can tell rectified from not.
  const RowErrors raw = row_errors(dots(left_raw), dots(right_raw), 520.0 * 0.2 / kPlaneZ_m);
  ASSERT_GE(raw.matched, 20);
  EXPECT_GT(raw.max_abs_px, 4.0);

  // Through the calibration file, as the composition root does it.
  StereoCamera rectified;
  const RemapTables maps = maps_from_calibration(load_stereo_calibration(write_calibration("good.yaml", calib)), rectified);
  ASSERT_FALSE(maps.empty());
  EXPECT_EQ(rectified.width, kWidth);
  EXPECT_EQ(rectified.height, kHeight);
  EXPECT_NEAR(rectified.baseline_m, cv::norm(calib.t), 1e-12);

  ImagePrepParams prep;
  prep.pattern = BayerPattern::kMono;
  prep.rectification = Rectification::kMaps;
  prep.scale = 1.0;
  ImagePreparer preparer(rectified, prep, maps);
  ASSERT_EQ(preparer.prepare(left_raw, right_raw, PixelFormat::kMono8), PrepStatus::kOk);
  const std::vector<cv::Point2d> left_dots = dots(preparer.left());
  const std::vector<cv::Point2d> right_dots = dots(preparer.right());
  const RowErrors rect = row_errors(left_dots, right_dots, rectified.f_px * rectified.baseline_m / kPlaneZ_m);
  EXPECT_GE(rect.matched, 20) << left_dots.size() << " left dots, " << right_dots.size() << " right dots";
  EXPECT_LT(rect.max_abs_px, 1.0) << "over " << rect.matched << " dots (raw: " << raw.max_abs_px << " px)";

  // Identity (rectification: none) leaves the raw images as they are.
  prep.rectification = Rectification::kNone;
  ImagePreparer identity(rectified, prep, maps);
  ASSERT_EQ(identity.prepare(left_raw, right_raw, PixelFormat::kMono8), PrepStatus::kOk);
  EXPECT_EQ(cv::countNonZero(identity.right() != right_raw), 0);
}

TEST(StereoRectification, CalibrationFileRoundTripsAndTakesOpenCvSampleNames) {
  const StereoCalibration calib = test_calibration();
  for (const bool m_names : {false, true}) {
    const StereoCalibration c = load_stereo_calibration(write_calibration(m_names ? "m.xml" : "k.yml", calib, "", m_names));
    EXPECT_EQ(c.width, kWidth);
    EXPECT_EQ(c.height, kHeight);
    EXPECT_LT(cv::norm(c.k_left, calib.k_left, cv::NORM_INF), 1e-12);
    EXPECT_LT(cv::norm(c.d_right, calib.d_right, cv::NORM_INF), 1e-12);
    EXPECT_LT(cv::norm(c.r, calib.r, cv::NORM_INF), 1e-12);
    EXPECT_LT(cv::norm(c.t, calib.t, cv::NORM_INF), 1e-12);
  }
  // R as a Rodrigues vector.
  StereoCalibration rv = calib;
  cv::Rodrigues(calib.r, rv.r);
  const StereoCalibration c = load_stereo_calibration(write_calibration("rvec.yaml", rv));
  EXPECT_LT(cv::norm(c.r, calib.r, cv::NORM_INF), 1e-9);
}

TEST(StereoRectification, BadCalibrationFilesAreRefusedNamingFileAndKey) {
  const StereoCalibration good = test_calibration();
  const auto expect_error = [](const std::filesystem::path& file, const std::string& key, const std::string& what) {
    const std::string e = load_error(file);
    EXPECT_NE(e.find(file.string()), std::string::npos) << e;
    EXPECT_NE(e.find(key), std::string::npos) << e;
    EXPECT_NE(e.find(what), std::string::npos) << e;
  };
  expect_error(temp_dir() / "absent.yaml", "", "no such file");
  {
    const std::filesystem::path junk = temp_dir() / "junk.yaml";
    std::ofstream(junk) << "this: [is not: {an opencv file\n";
    expect_error(junk, "", "not an OpenCV FileStorage file");
  }
  expect_error(write_calibration("no_t.yaml", good, "T"), "T: ", "missing");
  expect_error(write_calibration("no_k2.yaml", good, "K2"), "K2: ", "missing");
  expect_error(write_calibration("no_width.yaml", good, "image_width"), "image_width: ", "missing");

  StereoCalibration bad = good;
  bad.k_left = cv::Mat::eye(2, 3, CV_64F);
  expect_error(write_calibration("k_shape.yaml", bad), "K1: ", "3x3");
  bad = good;
  bad.d_right = (cv::Mat_<double>(1, 3) << 0.1, 0.2, 0.3);
  expect_error(write_calibration("d_count.yaml", bad), "D2: ", "distortion coefficients");
  bad = good;
  bad.r = (cv::Mat_<double>(3, 3) << 1, 0, 0, 0, 1, 0, 0, 0.5, 1);
  expect_error(write_calibration("r_skew.yaml", bad), "R: ", "not a rotation");
  bad = good;
  bad.t = cv::Mat::zeros(3, 1, CV_64F);
  expect_error(write_calibration("t_zero.yaml", bad), "T: ", "zero baseline");
  bad = good;
  bad.k_right.at<double>(0, 0) = std::nan("");
  expect_error(write_calibration("k_nan.yaml", bad), "K2: ", "non-finite");
}

}  // namespace
}  // namespace evigrid
